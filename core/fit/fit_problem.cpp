#include "core/fit/fit_problem.hpp"

#include "core/geom/distance_transform.hpp"
#include "core/geom/grid_surface.hpp"
#include "core/geom/surface_query.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ss::fit {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

std::string view_name(const FitViewInput& v, std::size_t i) {
  return "view " + std::to_string(i) + (v.camera.name.empty() ? "" : " (" + v.camera.name + ")");
}

void check_input(const FitViewInput& in, std::size_t i) {
  const Camera& c = in.camera;
  if (c.width <= 0 || c.height <= 0 || c.width > 16384 || c.height > 16384)
    throw std::invalid_argument(view_name(in, i) + ": camera size " + std::to_string(c.width) +
                                "x" + std::to_string(c.height) + " outside [1, 16384]");
  if (!(c.fx > 0) || !(c.fy > 0) || !std::isfinite(c.cx) || !std::isfinite(c.cy) ||
      !c.translation.allFinite() || !c.rotation.coeffs().allFinite() || !(c.rotation.norm() > 0))
    throw std::invalid_argument(view_name(in, i) +
                                ": camera has a non-positive focal length or "
                                "non-finite pose");
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  const auto size_error = [&](const char* what, std::size_t got) {
    return std::invalid_argument(view_name(in, i) + ": " + what + " has " + std::to_string(got) +
                                 " pixels, the camera's " + std::to_string(c.width) + "x" +
                                 std::to_string(c.height) + " image has " + std::to_string(n));
  };
  if (in.angle.size() != n) throw size_error("orientation map", in.angle.size());
  if (in.hair_mask.size() != n) throw size_error("hair mask", in.hair_mask.size());
  if (!in.variance.empty() && in.variance.size() != n)
    throw size_error("variance", in.variance.size());
  if (!in.body_mask.empty() && in.body_mask.size() != n)
    throw size_error("body mask", in.body_mask.size());
  for (std::size_t p = 0; p < in.variance.size(); ++p)
    if (!std::isfinite(in.variance[p]) || in.variance[p] < 0)
      throw std::invalid_argument(view_name(in, i) + ": variance at pixel (" +
                                  std::to_string(p % c.width) + ", " + std::to_string(p / c.width) +
                                  ") is " + std::to_string(in.variance[p]));
  for (std::size_t p = 0; p < in.angle.size(); ++p)
    if (std::isinf(in.angle[p]))
      throw std::invalid_argument(view_name(in, i) + ": orientation at pixel (" +
                                  std::to_string(p % c.width) + ", " + std::to_string(p / c.width) +
                                  ") is infinite");
}

FitView make_view(const FitViewInput& in, const FitProblemOptions& options) {
  FitView v;
  v.camera = in.camera;
  v.width = in.camera.width;
  v.height = in.camera.height;
  v.rotation = in.camera.rotation.normalized().toRotationMatrix();
  v.translation = in.camera.translation;
  const std::size_t n = static_cast<std::size_t>(v.width) * v.height;
  v.angle = in.angle;
  v.weight.assign(n, 0.0f);
  for (std::size_t p = 0; p < n; ++p) {
    if (in.hair_mask[p] <= 127 || !std::isfinite(in.angle[p])) continue;
    const double var = in.variance.empty() ? 1.0 : in.variance[p];
    const double conf = var > 0 ? 1.0 / (var * var) : options.max_confidence;
    v.weight[p] =
        static_cast<float>(std::min(conf, options.max_confidence) / options.max_confidence);
  }
  const float far = static_cast<float>(v.width + v.height);
  const auto distance = [&](const std::vector<std::uint8_t>& feature) {
    std::vector<float> d = geom::squared_distance_transform(feature, v.width, v.height, 1);
    for (float& x : d) x = std::isfinite(x) ? std::sqrt(x) : far;
    return d;
  };
  std::vector<std::uint8_t> feature(n);
  for (std::size_t p = 0; p < n; ++p) feature[p] = in.hair_mask[p] > 127;
  v.mask_distance = distance(feature);
  if (in.body_mask.empty()) {
    v.silhouette_distance = v.mask_distance;
  } else {
    for (std::size_t p = 0; p < n; ++p) feature[p] = feature[p] || in.body_mask[p] > 127;
    v.silhouette_distance = distance(feature);
  }
  return v;
}

// Inside flags of a closed mesh on the grid's nodes, by the crossings of one ray per column
// along +y (parity between sorted crossings).
std::vector<std::uint8_t> inside_nodes(const geom::SurfaceQuery& query, int mesh,
                                       const geom::ScalarGrid& grid) {
  std::vector<std::uint8_t> inside(grid.node_count(), 0);
  tbb::parallel_for(0, grid.nz, [&](int k) {
    for (int i = 0; i < grid.nx; ++i) {
      // Tiny irrational offsets keep the ray off mesh edges and vertices of regular meshes.
      const Eigen::Vector3f o =
          grid.position(i, 0, k) + Eigen::Vector3f(1.37e-6f, -grid.spacing, 2.71e-6f);
      const auto hits = query.crossings(o, Eigen::Vector3f::UnitY(),
                                        grid.spacing * static_cast<float>(grid.ny + 1), mesh);
      std::size_t h = 0;
      bool in = false;
      for (int j = 0; j < grid.ny; ++j) {
        const float y = grid.spacing * static_cast<float>(j + 1);
        while (h < hits.size() && hits[h].distance < y) in = !in, ++h;
        inside[grid.index(i, j, k)] = in;
      }
    }
  });
  return inside;
}

// build_fit_problem's argument checks, before any work: one message per mistake.
void check_problem_inputs(const std::vector<FitViewInput>& inputs, const MeshData& head,
                          const FitProblemOptions& options) {
  if (inputs.empty()) throw std::invalid_argument("build_fit_problem: no views");
  if (!(options.hull_cell > 0) || !(options.hull_margin >= 0) || options.depth_size < 8 ||
      !(options.max_confidence > 0))
    throw std::invalid_argument("build_fit_problem: bad options");
  for (std::size_t i = 0; i < inputs.size(); ++i) check_input(inputs[i], i);
  if (head.mesh.n_faces() == 0) throw std::invalid_argument("build_fit_problem: empty head mesh");
}

// The volume grid: the head's box grown by the margin, at the hull cell; also sets the
// problem's centre (of the head's box).
void allocate_hull_grid(const MeshData& head, const FitProblemOptions& options,
                        FitProblem* problem) {
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(kInf), hi = -lo;
  for (const auto& vh : head.mesh.vertices()) {
    const auto& p = head.mesh.point(vh);
    lo = lo.cwiseMin(Eigen::Vector3f(p[0], p[1], p[2]));
    hi = hi.cwiseMax(Eigen::Vector3f(p[0], p[1], p[2]));
  }
  problem->centre = (0.5f * (lo + hi)).cast<double>();
  lo.array() -= options.hull_margin;
  hi.array() += options.hull_margin;
  const float h = options.hull_cell;
  const Eigen::Vector3i n = ((hi - lo) / h).array().ceil().cast<int>() + 1;
  if (static_cast<double>(n.x()) * n.y() * n.z() > 64e6)
    throw std::invalid_argument("build_fit_problem: hull grid above 64 million nodes");
  problem->volume.allocate(lo, h, n.x(), n.y(), n.z());
}

// Visual hull on the grid's nodes: a node survives when every view that sees it (in front,
// inside the image) puts it on the person (hair or body mask).
std::vector<std::uint8_t> visual_hull(const std::vector<FitViewInput>& inputs,
                                      const std::vector<FitView>& views,
                                      const geom::ScalarGrid& grid) {
  std::vector<std::uint8_t> solid(grid.node_count(), 0);
  tbb::parallel_for(0, grid.nz, [&](int k) {
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        const Eigen::Vector3d p = grid.position(i, j, k).cast<double>();
        bool keep = true;
        for (std::size_t v = 0; v < inputs.size() && keep; ++v) {
          const FitView& view = views[v];
          const Eigen::Vector3d q = project_point(view, p);
          if (!(q.z() > 0)) continue;
          const int x = static_cast<int>(std::floor(q.x())),
                    y = static_cast<int>(std::floor(q.y()));
          if (x < 0 || y < 0 || x >= view.width || y >= view.height) continue;
          const std::size_t pix = static_cast<std::size_t>(y) * view.width + x;
          const bool on = inputs[v].hair_mask[pix] > 127 ||
                          (!inputs[v].body_mask.empty() && inputs[v].body_mask[pix] > 127);
          keep = on;
        }
        solid[grid.index(i, j, k)] = keep;
      }
  });
  return solid;
}

// The hair nodes: solid and outside the head; an empty set is an error, since the fit would
// have no volume to keep strands in.
std::vector<std::uint8_t> hair_nodes(const std::vector<std::uint8_t>& solid,
                                     const std::vector<std::uint8_t>& in_head) {
  std::vector<std::uint8_t> hair(solid.size());
  std::size_t count = 0;
  for (std::size_t i = 0; i < hair.size(); ++i) {
    hair[i] = solid[i] && !in_head[i];
    count += hair[i];
  }
  if (count == 0)
    throw std::invalid_argument(
        "build_fit_problem: the hair volume is empty (masks carve "
        "everything outside the head)");
  return hair;
}

// The boundary of the hair volume (the grid's signed distance) as a closed mesh.
std::shared_ptr<const MeshData> hair_volume_surface(const geom::ScalarGrid& grid) {
  auto mesh = std::make_shared<MeshData>(geom::closed_surface_of_field(grid));
  if (mesh->mesh.n_faces() == 0)
    throw std::invalid_argument("build_fit_problem: the hair volume has no surface");
  return mesh;
}

// Each view's depth buffer of head and hair surface (one ray per depth pixel) and the depth of
// the problem's centre, which scales its mask term.
void render_depth_buffers(const geom::SurfaceQuery& query, const FitProblemOptions& options,
                          FitProblem* problem) {
  for (FitView& view : problem->views) {
    view.depth_step = std::max(
        1, (std::max(view.width, view.height) + options.depth_size - 1) / options.depth_size);
    view.depth_width = (view.width + view.depth_step - 1) / view.depth_step;
    view.depth_height = (view.height + view.depth_step - 1) / view.depth_step;
    view.depth.assign(static_cast<std::size_t>(view.depth_width) * view.depth_height, kInf);
    const Eigen::Vector3f centre = view.camera.center().cast<float>();
    const Eigen::Matrix3f rt = view.rotation.transpose().cast<float>();
    tbb::parallel_for(0, view.depth_height, [&](int j) {
      for (int i = 0; i < view.depth_width; ++i) {
        const double x = (i + 0.5) * view.depth_step, y = (j + 0.5) * view.depth_step;
        const Eigen::Vector3f ray_cam(static_cast<float>((x - view.camera.cx) / view.camera.fx),
                                      static_cast<float>((y - view.camera.cy) / view.camera.fy),
                                      1.0f);
        const geom::SurfaceHit hit = query.pick(centre, rt * ray_cam);
        if (hit.valid())
          view.depth[static_cast<std::size_t>(j) * view.depth_width + i] =
              hit.distance / ray_cam.norm();
      }
    });
    view.mask_depth = (view.rotation * problem->centre + view.translation).z();
    if (!(view.mask_depth > 0)) view.mask_depth = 1.0;
  }
}

// Chamfer targets: up to options.surface_samples vertices of the hair surface, evenly over the
// candidates, that lie away from the head (head_sdf) and that some view sees inside its hair
// mask.
void pick_surface_samples(const std::vector<FitViewInput>& inputs, const geom::ScalarGrid& head_sdf,
                          const FitProblemOptions& options, FitProblem* problem) {
  const TriMesh& hm = problem->hair_surface->mesh;
  const std::size_t nv = hm.n_vertices();
  const float h = options.hull_cell;
  std::vector<std::uint8_t> keep(nv, 0);
  tbb::parallel_for(std::size_t(0), nv, [&](std::size_t vi) {
    const auto& q = hm.point(TriMesh::VertexHandle(static_cast<int>(vi)));
    const Eigen::Vector3d p(q[0], q[1], q[2]);
    if (head_sdf.sample(p.cast<float>()) < 2 * h) return;
    for (std::size_t v = 0; v < problem->views.size(); ++v) {
      const FitView& view = problem->views[v];
      const Eigen::Vector3d u = project_point(view, p);
      if (!(u.z() > 0)) continue;
      const int x = static_cast<int>(std::floor(u.x())), y = static_cast<int>(std::floor(u.y()));
      if (x < 0 || y < 0 || x >= view.width || y >= view.height) continue;
      if (inputs[v].hair_mask[static_cast<std::size_t>(y) * view.width + x] <= 127) continue;
      if (u.z() <= view.depth_at(u.x(), u.y()) + options.surface_visibility_tolerance) {
        keep[vi] = 1;
        return;
      }
    }
  });
  std::vector<std::size_t> kept;
  for (std::size_t vi = 0; vi < nv; ++vi)
    if (keep[vi]) kept.push_back(vi);
  const std::size_t want = std::min(kept.size(), options.surface_samples);
  problem->surface_samples.resize(static_cast<Eigen::Index>(want), 3);
  for (std::size_t s = 0; s < want; ++s) {
    const std::size_t vi = kept[s * kept.size() / want];
    const auto& q = hm.point(TriMesh::VertexHandle(static_cast<int>(vi)));
    problem->surface_samples.row(static_cast<Eigen::Index>(s)) << q[0], q[1], q[2];
  }
}

}  // namespace

FitProblem build_fit_problem(const std::vector<FitViewInput>& inputs, const MeshData& head,
                             const MeshData* hair_mesh, const FitProblemOptions& options) {
  check_problem_inputs(inputs, head, options);

  FitProblem problem;
  problem.views.resize(inputs.size());
  tbb::parallel_for(std::size_t(0), inputs.size(),
                    [&](std::size_t i) { problem.views[i] = make_view(inputs[i], options); });

  auto head_ptr = std::make_shared<MeshData>(head);
  std::shared_ptr<const MeshData> hair_ptr;
  if (hair_mesh) {
    if (hair_mesh->mesh.n_faces() == 0)
      throw std::invalid_argument("build_fit_problem: empty hair mesh");
    hair_ptr = std::make_shared<MeshData>(*hair_mesh);
  }
  std::vector<geom::SurfaceMesh> meshes = {geom::SurfaceMesh{head_ptr}};
  if (hair_ptr) meshes.push_back(geom::SurfaceMesh{hair_ptr});
  geom::SurfaceQuery query(meshes);
  if (!query.is_closed(0))
    throw std::invalid_argument("build_fit_problem: the head mesh is not closed");

  // The hair volume: inside the hair mesh when it is closed, else the visual hull; outside the
  // head either way.
  allocate_hull_grid(head, options, &problem);
  geom::ScalarGrid& grid = problem.volume;
  const std::vector<std::uint8_t> in_head = inside_nodes(query, 0, grid);
  const std::vector<std::uint8_t> solid = hair_ptr && query.is_closed(1)
                                              ? inside_nodes(query, 1, grid)
                                              : visual_hull(inputs, problem.views, grid);
  geom::signed_distance_from_inside(hair_nodes(solid, in_head), &grid);

  // The hair surface: the given mesh, else the boundary of the hair volume.
  if (!hair_ptr) {
    hair_ptr = hair_volume_surface(grid);
    query.set_meshes({geom::SurfaceMesh{head_ptr}, geom::SurfaceMesh{hair_ptr}});
  }
  problem.hair_surface = hair_ptr;

  render_depth_buffers(query, options, &problem);
  tbb::parallel_for(std::size_t(0), problem.views.size(), [&](std::size_t i) {
    problem.views[i].index = index_fit_view(problem.views[i]);
  });

  geom::ScalarGrid head_sdf;
  head_sdf.allocate(grid.origin, grid.spacing, grid.nx, grid.ny, grid.nz);
  geom::signed_distance_from_inside(in_head, &head_sdf);
  pick_surface_samples(inputs, head_sdf, options, &problem);
  return problem;
}

}  // namespace ss::fit
