#include "core/fit/fit_synthetic.hpp"

#include "core/synthetic/capture_render.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "core/synthetic/synth_capture.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ss::fit {

std::vector<FitViewInput> render_fit_views(const CameraRigData& rig, const MeshData& head,
                                           const StrandSetData& strands, float variance) {
  std::vector<FitViewInput> views(rig.cameras.size());
  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const synthetic::CaptureImage image =
        synthetic::render_strand_directions(rig.cameras[i], &head, strands);
    FitViewInput& v = views[i];
    v.camera = rig.cameras[i];
    v.angle = image.direction;
    v.variance.assign(v.angle.size(), variance);
    v.hair_mask = image.hair_mask;
    v.body_mask = image.body_mask;
  }
  return views;
}

SyntheticFitScene make_synthetic_fit_scene(const SyntheticFitSceneOptions& o) {
  SyntheticFitScene scene;
  synthetic::HeadParams head_params;
  head_params.seed = o.seed;
  head_params.resolution = o.head_resolution;
  scene.head = synthetic::make_head_bust(head_params);
  synthetic::HairParams hair = synthetic::hair_params(o.style);
  hair.seed = o.seed;
  hair.head = head_params;
  hair.strands = o.strands;
  scene.truth = synthetic::grow_hairstyle(scene.head, hair);
  // Framing as synth-capture does: the box of head and hair, the sphere through its farthest
  // point.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (Eigen::Index i = 0; i < scene.truth.positions.rows(); ++i) {
    lo = lo.cwiseMin(scene.truth.positions.row(i).transpose().cast<double>());
    hi = hi.cwiseMax(scene.truth.positions.row(i).transpose().cast<double>());
  }
  for (std::size_t v = 0; v < scene.head.mesh.n_vertices(); ++v) {
    if (static_cast<RegionLabel>(scene.head.labels[v]) == RegionLabel::Body) continue;
    const auto& p = scene.head.mesh.point(TriMesh::VertexHandle(static_cast<int>(v)));
    lo = lo.cwiseMin(Eigen::Vector3d(p[0], p[1], p[2]));
    hi = hi.cwiseMax(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  const Eigen::Vector3d target = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  scene.rig = synthetic::make_capture_cameras(o.views, o.size, o.size, target, radius,
                                              38 * std::numbers::pi / 180);
  scene.views = render_fit_views(scene.rig, scene.head, scene.truth);
  return scene;
}

}  // namespace ss::fit
