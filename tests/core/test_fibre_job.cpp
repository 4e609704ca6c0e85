// The fibre job as the groom command and the Groom workspace run it.
#include <gtest/gtest.h>

#include "core/groom/fibre_job.hpp"

namespace ss::groom {
namespace {

FibreJobOptions few_fibres() {
  FibreJobOptions o;
  o.description.fibre_count = 500;
  o.description.fibres.points = 16;
  return o;
}

TEST(FibreJob, DemoFibresAreKeptInsideTheVolumeOfItsHairstyle) {
  const FibreSource source = demo_fibre_source(synthetic::HairPreset::Wavy);
  EXPECT_EQ(source.guides->curves.strand_count(), 48u);
  JobProgress progress;
  const FibreJobResult r = run_fibre_job(source, few_fibres(), &progress);
  EXPECT_EQ(r.fibres.strand_count(), 500u);
  EXPECT_EQ(r.roots, 500u);
  EXPECT_GT(r.scalp_area_m2, 0.0);
  ASSERT_TRUE(r.volume);
  EXPECT_EQ(r.volume_from, "the demo's hairstyle");
  EXPECT_GE(r.inside_after, r.inside_before);
  EXPECT_TRUE(r.note.empty());
  EXPECT_DOUBLE_EQ(progress.fraction(), 1.0);
}

TEST(FibreJob, AGivenVolumeIsUsedAsItIsAndNoContainmentBuildsNone) {
  const FibreSource source = demo_fibre_source(synthetic::HairPreset::Straight);
  FibreJobOptions o = few_fibres();
  o.contain = false;
  FibreGenerator generator;
  const FibreJobResult loose = run_fibre_job(source, o, nullptr, &generator);
  EXPECT_FALSE(loose.volume);
  o.contain = true;
  o.volume = std::make_shared<const geom::HairVolume>(
      geom::build_hair_volume(*source.mesh, *source.volume_strands));
  const FibreJobResult inside = run_fibre_job(source, o, nullptr, &generator);
  EXPECT_EQ(inside.volume, o.volume);
  EXPECT_EQ(inside.volume_from, "the given volume");
  EXPECT_EQ(inside.fibres.strand_count(), loose.fibres.strand_count());
}

TEST(FibreJob, CancelledBeforeTheVolumeThrows) {
  const FibreSource source = demo_fibre_source(synthetic::HairPreset::Wavy);
  JobProgress progress;
  progress.request_cancel();
  EXPECT_THROW(run_fibre_job(source, few_fibres(), &progress), JobCancelled);
}

TEST(FibreJob, ASceneWithoutScalpOrGuidesIsNamed) {
  Scene scene;
  try {
    scene_fibre_source(scene, "empty.ssproj");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.ssproj: no mesh"), std::string::npos);
  }
}

}  // namespace
}  // namespace ss::groom
