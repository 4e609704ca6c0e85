// A labelled head for any capture: the template fitted to masks alone, a moved mesh aligned
// back, masks of the whole person, and the errors of captures where no head can be found.
#include "core/fit/capture_head.hpp"
#include "core/fit/fit_capture.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/metrics/head_metrics.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/synthetic_capture.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

namespace ss::fit {
namespace {

namespace fs = std::filesystem;

// A synthetic capture of 16 views (seed 3, so the head differs from the template's canonical
// proportions), written afresh for the running test.
fs::path make_capture() {
  return test::write_test_capture(test::own_output_dir("capture_head") / "capture", 16, 384, 384,
                                  3000, 3);
}

MeshData true_head() {
  synthetic::HeadParams params;
  params.seed = 3;
  return synthetic::make_head_bust(params);
}

double mean_head_distance(const MeshData& truth, const MeshData& built) {
  return compare_heads(truth, built).mean_distance;
}

double scalp_iou(const MeshData& truth, const MeshData& built) {
  return compare_heads(truth, built).scalp_iou;
}

std::string error_of(const fs::path& dir, const fs::path& mesh = {}, bool use_template = false) {
  try {
    find_capture_head(dir, {mesh, nullptr, use_template});
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(CaptureHead, TemplateFittedToMasksAloneFindsTheHeadAndItsScalp) {
  const fs::path dir = make_capture();
  fs::remove(dir / "head.obj");
  const CaptureHead head = find_capture_head(dir);
  EXPECT_EQ(head.masks, BodyMaskKind::Head);
  EXPECT_NE(head.method.find("template bust fitted"), std::string::npos) << head.method;
  const MeshData truth = true_head();
  EXPECT_LT(mean_head_distance(truth, *head.head), 0.004);
  EXPECT_GE(scalp_iou(truth, *head.head), 0.8);
  EXPECT_GT(head.head->count_label(RegionLabel::Body), 0u);
}

TEST(CaptureHead, MovedAndScaledMeshIsAlignedBackAndLabelled) {
  const fs::path dir = make_capture();
  MeshData moved = read_mesh_file(dir / "head.obj");
  const Eigen::Affine3f pose = Eigen::Translation3f(0.05f, -0.03f, 0.04f) *
                               Eigen::AngleAxisf(0.35f, Eigen::Vector3f::UnitY()) *
                               Eigen::Scaling(1.12f);
  for (const auto v : moved.mesh.vertices()) {
    const auto& q = moved.mesh.point(v);
    const Eigen::Vector3f p = pose * Eigen::Vector3f(q[0], q[1], q[2]);
    moved.mesh.set_point(v, {p.x(), p.y(), p.z()});
  }
  write_mesh_file(dir / "moved.obj", moved);
  const CaptureHead head = find_capture_head(dir, {dir / "moved.obj", nullptr, false});
  EXPECT_NEAR(head.scale, 1 / 1.12, 0.02);
  EXPECT_LT(head.residual, 0.004);
  const MeshData truth = true_head();
  EXPECT_LT(mean_head_distance(truth, *head.head), 0.003);
  EXPECT_GE(scalp_iou(truth, *head.head), 0.8);
  EXPECT_EQ(head.head->source_path, (dir / "moved.obj").string());
}

TEST(CaptureHead, PersonMasksStillPlaceTheHead) {
  const fs::path dir = make_capture();
  fs::remove(dir / "head.obj");
  for (const auto& entry : fs::directory_iterator(dir / "masks" / "body")) {
    Image8 body = read_png8(entry.path());
    const Image8 hair = read_png8(dir / "masks" / "hair" / entry.path().filename());
    for (std::size_t p = 0; p < body.pixels.size(); ++p)
      body.pixels[p] = std::max(body.pixels[p], hair.pixels[p]);
    write_png(entry.path(), body);
  }
  const CaptureHead head = find_capture_head(dir);
  EXPECT_EQ(head.masks, BodyMaskKind::Person);
  const MeshData truth = true_head();
  // The skull under the hair is the template's: nothing in such masks shows it.
  EXPECT_LT(mean_head_distance(truth, *head.head), 0.012);
  EXPECT_GE(scalp_iou(truth, *head.head), 0.6);
}

TEST(CaptureHead, CapturesWithoutAHeadToFindAreClearErrors) {
  const fs::path dir = make_capture();
  // A mesh five times too small for this head is one in other units.
  MeshData tiny = true_head();
  for (const auto v : tiny.mesh.vertices()) tiny.mesh.set_point(v, tiny.mesh.point(v) * 0.2f);
  write_mesh_file(dir / "tiny.ply", tiny);
  std::string e = error_of(dir, dir / "tiny.ply");
  EXPECT_NE(e.find("tiny.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("other units"), std::string::npos) << e;
  // A box the size of a head fits no head: the residual is given.
  MeshData box;
  std::vector<TriMesh::VertexHandle> corner;
  for (int i = 0; i < 8; ++i)
    corner.push_back(box.mesh.add_vertex(
        {(i & 1 ? 0.09f : -0.09f), (i & 2 ? 0.1f : -0.2f), (i & 4 ? 0.1f : -0.1f)}));
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) box.mesh.add_face(corner[f[0]], corner[f[1]], corner[f[2]]);
  write_mesh_file(dir / "box.ply", box);
  e = error_of(dir, dir / "box.ply");
  EXPECT_NE(e.find("box.ply"), std::string::npos) << e;
  EXPECT_NE(e.find("residual"), std::string::npos) << e;
  // A body mask of another size is named with both sizes.
  const fs::path first = *fs::directory_iterator(dir / "masks" / "body");
  Image8 small{32, 32, 1, std::vector<std::uint8_t>(32 * 32, 255)};
  const Image8 original = read_png8(first);
  write_png(first, small);
  e = error_of(dir, {}, true);
  EXPECT_NE(e.find(first.filename().string()), std::string::npos) << e;
  write_png(first, original);
  // Nearly empty body masks leave no hull to place a head in.
  for (const auto& entry : fs::directory_iterator(dir / "masks" / "body")) {
    Image8 body = read_png8(entry.path());
    std::fill(body.pixels.begin(), body.pixels.end(), 0);
    body.pixels[body.pixels.size() / 2] = 255;
    write_png(entry.path(), body);
  }
  e = error_of(dir, {}, true);
  EXPECT_NE(e.find(dir.string()), std::string::npos) << e;
  EXPECT_NE(e.find("hull"), std::string::npos) << e;
  // Without body masks the head cannot be told from the hair.
  fs::remove_all(dir / "masks" / "body");
  e = error_of(dir, {}, true);
  EXPECT_NE(e.find("no body masks"), std::string::npos) << e;
}

}  // namespace
}  // namespace ss::fit
