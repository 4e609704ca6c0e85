#include "core/capture/visual_hull.hpp"

#include "core/geom/grid_surface.hpp"
#include "core/io/text_words.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss {

namespace {

void check_camera(const Camera& c) {
  if (c.width <= 0 || c.height <= 0 || !(c.fx > 0) || !(c.fy > 0))
    throw std::invalid_argument("camera " + quote_token(c.name) +
                                " has no positive size or focal length");
}

// A camera reduced to what projection needs, with the rotation as a matrix.
struct Projector {
  Eigen::Matrix3f rotation;
  Eigen::Vector3f translation;
  float fx, fy, cx, cy;
  int width, height;
  const std::uint8_t* mask;

  explicit Projector(const SilhouetteView& v)
      : rotation(v.camera.rotation.toRotationMatrix().cast<float>()),
        translation(v.camera.translation.cast<float>()),
        fx(static_cast<float>(v.camera.fx)),
        fy(static_cast<float>(v.camera.fy)),
        cx(static_cast<float>(v.camera.cx)),
        cy(static_cast<float>(v.camera.cy)),
        width(v.camera.width),
        height(v.camera.height),
        mask(v.mask.data()) {}

  // -1 when the view does not see p, else 1 inside the mask and 0 outside.
  int classify(const Eigen::Vector3f& p) const {
    const Eigen::Vector3f c = rotation * p + translation;
    if (!(c.z() > 0)) return -1;
    const float x = fx * c.x() / c.z() + cx, y = fy * c.y() / c.z() + cy;
    if (!(x >= 0 && y >= 0 && x < static_cast<float>(width) && y < static_cast<float>(height)))
      return -1;
    const std::size_t pix = static_cast<std::size_t>(y) * width + static_cast<std::size_t>(x);
    return mask[pix] > 127 ? 1 : 0;
  }
};

void check_views(const std::vector<SilhouetteView>& views) {
  if (views.empty()) throw std::invalid_argument("visual hull: no views");
  for (const SilhouetteView& v : views) {
    check_camera(v.camera);
    if (v.mask.size() != static_cast<std::size_t>(v.camera.width) * v.camera.height)
      throw std::invalid_argument("visual hull: the mask of camera " + quote_token(v.camera.name) +
                                  " does not have the camera's size");
  }
}

}  // namespace

HullBox camera_look_box(const std::vector<Camera>& cameras) {
  if (cameras.size() < 2) throw std::invalid_argument("camera_look_box: fewer than two cameras");
  // Least-squares point nearest to all axes: sum (I - d d^T) (x - c) = 0.
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Camera& c : cameras) {
    check_camera(c);
    const Eigen::Vector3d d = c.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += m;
    b += m * c.center();
  }
  // `a` is symmetric positive semi-definite, singular when every axis is parallel.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(a);
  const Eigen::Vector3d lambda = eigen.eigenvalues();  // ascending
  if (!(lambda(0) > 1e-6 * lambda(2)))
    throw std::invalid_argument("camera_look_box: the optical axes do not meet (parallel cameras)");
  const Eigen::Vector3d centre =
      eigen.eigenvectors() * (eigen.eigenvectors().transpose() * b).cwiseQuotient(lambda);
  std::vector<double> half;
  for (const Camera& c : cameras) {
    const double depth = (c.rotation * centre + c.translation).z();
    if (depth > 0) half.push_back(depth * 0.5 * std::min(c.width / c.fx, c.height / c.fy));
  }
  if (half.size() < 2)
    throw std::invalid_argument("camera_look_box: the optical axes meet behind the cameras");
  std::nth_element(half.begin(), half.begin() + half.size() / 2, half.end());
  const float h = static_cast<float>(half[half.size() / 2]);
  return {centre.cast<float>().array() - h, centre.cast<float>().array() + h};
}

VisualHull carve_visual_hull(const std::vector<SilhouetteView>& views, const HullBox& box,
                             const VisualHullOptions& options) {
  check_views(views);
  const Eigen::Vector3f size = box.hi - box.lo;
  if (!box.lo.allFinite() || !box.hi.allFinite() || !(size.minCoeff() > 0))
    throw std::invalid_argument("visual hull: empty or non-finite box");
  if (options.resolution < 8 || options.resolution > 1024 || options.min_views < 1)
    throw std::invalid_argument("visual hull: resolution outside [8, 1024] or min_views < 1");
  const float cell = size.maxCoeff() / static_cast<float>(options.resolution - 1);
  const Eigen::Vector3i n = (size / cell).array().ceil().cast<int>() + 1;
  std::vector<Projector> projectors;
  for (const SilhouetteView& v : views) projectors.emplace_back(v);

  VisualHull hull;
  hull.field.allocate(box.lo, cell, n.x(), n.y(), n.z());
  const geom::ScalarGrid& grid = hull.field;
  std::vector<std::uint8_t> solid(grid.node_count(), 0);
  tbb::parallel_for(0, grid.nz, [&](int k) {
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        const Eigen::Vector3f p = grid.position(i, j, k);
        int seen = 0;
        bool inside = true;
        for (const Projector& view : projectors) {
          const int c = view.classify(p);
          if (c < 0) continue;
          ++seen;
          if (c == 0) {
            inside = false;
            break;
          }
        }
        solid[grid.index(i, j, k)] = inside && seen >= options.min_views;
      }
  });
  for (std::uint8_t s : solid) hull.solid_nodes += s;
  if (hull.solid_nodes == 0)
    throw std::invalid_argument(
        "visual hull: nothing is inside every silhouette (empty masks, or cameras that do not "
        "look at one subject)");
  geom::signed_distance_from_inside(solid, &hull.field);
  hull.surface = geom::closed_surface_of_field(hull.field);
  return hull;
}

}  // namespace ss
