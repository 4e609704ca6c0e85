// Tests of the groom description and the fibre generator: fibres with root normals from a scene
// or from payloads, reuse of roots and binding across guide edits, root normals of guides, and
// errors for missing nodes.
#include "core/groom/groom.hpp"

#include "core/synthetic/demo_scene.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <stdexcept>

namespace ss::groom {
namespace {

using Vec3 = Eigen::Vector3f;

struct DemoScene {
  Scene scene;
  synthetic::DemoNodes nodes;
  DemoScene() { nodes = synthetic::build_demo_scene(scene, synthetic::HairPreset::Straight); }
  std::shared_ptr<const MeshData> head() const { return scene.find(nodes.head)->as<MeshData>(); }
  std::shared_ptr<const GuideSetData> guides() const {
    return scene.find(nodes.guides)->as<GuideSetData>();
  }
};

const DemoScene& demo() {
  static const DemoScene d;
  return d;
}

bool same_positions(const StrandSetData& a, const StrandSetData& b) {
  return a.positions.size() == b.positions.size() &&
         std::memcmp(a.positions.data(), b.positions.data(), sizeof(float) * a.positions.size()) ==
             0;
}

TEST(Groom, GeneratesFibresFromTheScene) {
  GroomDescription desc;
  desc.guides = demo().nodes.guides;
  desc.fibre_count = 1500;
  desc.fibres.points = 40;
  const StrandSetData fibres = generate_fibres(demo().scene, desc);
  EXPECT_TRUE(fibres.validate().empty());
  ASSERT_EQ(fibres.strand_count(), 1500u);
  EXPECT_EQ(fibres.point_count(), 1500u * 40u);
  ASSERT_EQ(fibres.root_normals.rows(), 1500);
  for (Eigen::Index s = 0; s < 1500; ++s)
    ASSERT_NEAR(fibres.root_normals.row(s).norm(), 1.0f, 1e-5f);
  // The same through payloads.
  const StrandSetData again = generate_fibres(*demo().head(), *demo().guides(), desc);
  EXPECT_TRUE(same_positions(fibres, again));
  // Fibres hang down like the guides they come from: tips below roots on average.
  double drop = 0;
  for (std::size_t s = 0; s < fibres.strand_count(); ++s)
    drop += fibres.root(s).y() - fibres.positions(fibres.offsets[s + 1] - 1, 1);
  EXPECT_GT(drop / 1500, 0.05);
}

TEST(Groom, RegenerationReusesRootsAndBinding) {
  GroomDescription desc;
  desc.fibre_count = 2000;
  FibreGenerator gen;
  const auto head = demo().head();
  GuideSetData guides = *demo().guides();
  const StrandSetData first = gen.generate(head, guides, desc);
  EXPECT_FALSE(gen.last_reuse().roots);
  EXPECT_FALSE(gen.last_reuse().binding);
  // A guide edit that keeps the roots: both reused, fibres follow the edit.
  for (std::uint32_t i = guides.curves.offsets[5] + 1; i < guides.curves.offsets[6]; ++i)
    guides.curves.positions(i, 0) += 0.01f;
  const StrandSetData edited = gen.generate(head, guides, desc);
  EXPECT_TRUE(gen.last_reuse().roots);
  EXPECT_TRUE(gen.last_reuse().binding);
  EXPECT_FALSE(same_positions(first, edited));
  // Identical to a fresh generation.
  EXPECT_TRUE(same_positions(edited, generate_fibres(*head, guides, desc)));
  // Moving a guide root rebinds, keeping the roots.
  guides.curves.positions.row(guides.curves.offsets[7]) += Eigen::RowVector3f(0.002f, 0, 0);
  gen.generate(head, guides, desc);
  EXPECT_TRUE(gen.last_reuse().roots);
  EXPECT_FALSE(gen.last_reuse().binding);
  // Another count resamples the roots.
  desc.fibre_count = 1000;
  EXPECT_EQ(gen.generate(head, guides, desc).strand_count(), 1000u);
  EXPECT_FALSE(gen.last_reuse().roots);
  desc.binding.weighting = FibreWeighting::Barycentric;
  gen.generate(head, guides, desc);
  EXPECT_TRUE(gen.last_reuse().roots);
  EXPECT_FALSE(gen.last_reuse().binding);
  gen.reset();
  EXPECT_EQ(gen.roots().size(), 0u);
}

TEST(Groom, GuideRootNormalsFromStoredBoundOrClosestFaces) {
  const GuideSetData& guides = *demo().guides();
  const MeshData& head = *demo().head();
  const PointMatrix stored = guide_root_normals(guides, head);
  EXPECT_TRUE(stored.isApprox(guides.curves.root_normals, 1e-5f));
  GuideSetData bound = guides;
  bound.curves.root_normals.resize(0, 3);
  const PointMatrix from_faces = guide_root_normals(bound, head);
  GuideSetData unbound = bound;
  unbound.root_faces.assign(unbound.root_faces.size(), -1);
  const PointMatrix from_closest = guide_root_normals(unbound, head);
  for (Eigen::Index g = 0; g < stored.rows(); ++g) {
    EXPECT_GT(from_faces.row(g).dot(stored.row(g)), 0.99f) << g;
    EXPECT_GT(from_closest.row(g).dot(stored.row(g)), 0.99f) << g;
    EXPECT_NEAR(from_closest.row(g).norm(), 1.0f, 1e-5f);
  }
}

TEST(Groom, RejectsMissingNodesAndInputs) {
  GroomDescription desc;
  desc.guides = demo().nodes.head;  // a mesh, not a guide set
  EXPECT_THROW(generate_fibres(demo().scene, desc), std::invalid_argument);
  desc.guides = 999;
  EXPECT_THROW(generate_fibres(demo().scene, desc), std::invalid_argument);
  desc.guides = demo().nodes.guides;
  desc.mesh = demo().nodes.cameras;
  EXPECT_THROW(generate_fibres(demo().scene, desc), std::invalid_argument);
  FibreGenerator gen;
  EXPECT_THROW(gen.generate(nullptr, *demo().guides(), GroomDescription{}), std::invalid_argument);
  EXPECT_THROW(gen.generate(demo().head(), GuideSetData{}, GroomDescription{}),
               std::invalid_argument);
  GroomDescription none;
  none.fibre_count = 0;
  EXPECT_THROW(gen.generate(demo().head(), *demo().guides(), none), std::invalid_argument);
}

}  // namespace
}  // namespace ss::groom
