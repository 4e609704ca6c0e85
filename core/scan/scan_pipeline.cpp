#include "core/scan/scan_pipeline.hpp"

#include "core/scan/correspondence.hpp"
#include "core/scan/detail_energy.hpp"
#include "core/scan/hair_region.hpp"
#include "core/scan/icp.hpp"
#include "core/scan/multiview_registration.hpp"
#include "core/scan/poisson_client.hpp"
#include "core/scan/surface_error.hpp"
#include "core/scan/temporal_average.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace ss::scan {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

class Stages {
 public:
  Stages(ScanReport& report, const ScanProgress* progress) : report_(report), progress_(progress) {}
  void begin(const char* name) {
    check_cancel();
    name_ = name;
    start_ = Clock::now();
    report(0);
  }
  void report(double fraction) const {
    if (progress_ && progress_->on_progress) progress_->on_progress(name_, fraction);
  }
  double end() {
    const double s = seconds_since(start_);
    report_.seconds_per_stage.emplace_back(name_, s);
    return s;
  }
  void check_cancel() const {
    if (progress_ && progress_->cancel && progress_->cancel->load()) throw ScanCancelled();
  }
  const std::atomic<bool>* cancel() const { return progress_ ? progress_->cancel : nullptr; }

 private:
  ScanReport& report_;
  const ScanProgress* progress_;
  std::string name_;
  Clock::time_point start_;
};

// Area-weighted vertex normals of `mesh` at its current points, turned towards the camera.
void update_normals(ViewMesh& mesh) {
  mesh.normals.assign(mesh.points.size(), Eigen::Vector3f::Zero());
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f& a = mesh.points[static_cast<std::size_t>(t[0])];
    const Eigen::Vector3f n = (mesh.points[static_cast<std::size_t>(t[1])] - a)
                                  .cross(mesh.points[static_cast<std::size_t>(t[2])] - a);
    for (int k = 0; k < 3; ++k) mesh.normals[static_cast<std::size_t>(t[k])] += n;
  }
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    Eigen::Vector3f& n = mesh.normals[i];
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(-mesh.points[i].normalized());
    if (n.dot(mesh.points[i]) > 0) n = -n;
  }
}

// The other views merged into one mesh in the common frame, for ICP of one view against all.
ViewMesh merge_others(const std::vector<ViewMesh>& meshes,
                      const std::vector<Eigen::Isometry3d>& poses, std::size_t skip) {
  ViewMesh merged;
  for (std::size_t v = 0; v < meshes.size(); ++v) {
    if (v == skip) continue;
    const ViewMesh& m = meshes[v];
    const int base = static_cast<int>(merged.points.size());
    const Eigen::Matrix3f R = poses[v].linear().cast<float>();
    const Eigen::Vector3f t = poses[v].translation().cast<float>();
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      merged.points.push_back(R * m.points[i] + t);
      merged.normals.push_back(R * m.normals[i]);
      merged.hair.push_back(m.hair.empty() ? 0 : m.hair[i]);
      merged.pixel.push_back(0);
      merged.depth_variance.push_back(0.f);
      merged.amplitude.push_back(0.f);
    }
    for (const auto& tri : m.triangles)
      merged.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
  return merged;
}

// Correspondences of every ordered pair of views that overlap, on the whole surface (hair
// included: its sides are what the energy pulls together).
std::vector<ViewCorrespondences> all_correspondences(const std::vector<ViewMesh>& meshes,
                                                     const std::vector<Eigen::Isometry3d>& poses,
                                                     const CorrespondenceOptions& options,
                                                     std::size_t min_pairs) {
  const std::size_t r = meshes.size();
  std::vector<std::unique_ptr<MeshPointIndex>> index(r);
  tbb::parallel_for(std::size_t(0), r, [&](std::size_t v) {
    index[v] = std::make_unique<MeshPointIndex>(meshes[v], poses[v]);
  });
  std::vector<ViewCorrespondences> out;
  for (std::size_t i = 0; i < r; ++i)
    for (std::size_t j = 0; j < r; ++j) {
      if (i == j) continue;
      ViewCorrespondences c;
      c.source_view = static_cast<int>(i);
      c.target_view = static_cast<int>(j);
      c.pairs = find_correspondences(meshes[i], poses[i], *index[j], options);
      if (c.pairs.size() >= min_pairs) out.push_back(std::move(c));
    }
  return out;
}

struct OrientedPoints {
  std::vector<Eigen::Vector3f> points, normals;
  std::vector<std::uint8_t> labels;
};

OrientedPoints oriented_points(const std::vector<ViewMesh>& meshes,
                               const std::vector<Eigen::Isometry3d>& poses) {
  OrientedPoints o;
  for (std::size_t v = 0; v < meshes.size(); ++v) {
    const Eigen::Matrix3f R = poses[v].linear().cast<float>();
    const Eigen::Vector3f t = poses[v].translation().cast<float>();
    const ViewMesh& m = meshes[v];
    for (std::size_t i = 0; i < m.points.size(); ++i) {
      o.points.push_back(R * m.points[i] + t);
      o.normals.push_back(R * m.normals[i]);
      o.labels.push_back(static_cast<std::uint8_t>(
          m.hair.empty() || !m.hair[i] ? RegionLabel::Body : RegionLabel::Hair));
    }
  }
  return o;
}

// Closes every opening of `mesh` with a fan of triangles around the opening's centroid. Poisson
// cuts its surface open where the implicit function of an open scan (nothing seen under the bust
// or, with few views, behind it) leaves the reconstruction cube: the openings are planar loops on
// the cube's faces, and a fan caps them as a plane cut would. Returns the number of openings.
int cap_openings(MeshData& data) {
  TriMesh& m = data.mesh;
  std::vector<std::vector<TriMesh::VertexHandle>> loops;
  std::vector<bool> seen(m.n_halfedges(), false);
  for (const auto start : m.halfedges()) {
    if (!m.is_boundary(start) || seen[static_cast<std::size_t>(start.idx())]) continue;
    std::vector<TriMesh::VertexHandle> loop;
    auto h = start;
    do {
      seen[static_cast<std::size_t>(h.idx())] = true;
      loop.push_back(m.from_vertex_handle(h));
      h = m.next_halfedge_handle(h);
    } while (h != start && loop.size() <= m.n_halfedges());
    loops.push_back(std::move(loop));
  }
  for (const auto& loop : loops) {
    OpenMesh::Vec3f centre(0, 0, 0);
    for (const auto v : loop) centre += m.point(v);
    centre /= static_cast<float>(loop.size());
    const auto c = m.add_vertex(centre);
    // A boundary halfedge a -> b has no face; the face (a, b, c) takes it.
    for (std::size_t i = 0; i < loop.size(); ++i)
      m.add_face(loop[i], loop[(i + 1) % loop.size()], c);
  }
  if (!loops.empty()) data.update_normals();
  return static_cast<int>(loops.size());
}

// The Poisson surface of the points, closed and labelled.
MeshData reconstruct(const OrientedPoints& o, const ScanOptions& options,
                     const std::atomic<bool>* cancel) {
  PoissonOptions p;
  p.helper = options.poisson_helper;
  p.depth = options.poisson_depth;
  p.threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // A little room around the points, so the openings to cap are few.
  p.scale = 1.3f;
  MeshData mesh;
  try {
    mesh = poisson_reconstruct(o.points, o.normals, p, cancel);
  } catch (const PoissonCancelled&) {
    throw ScanCancelled();
  }
  cap_openings(mesh);
  transfer_labels(mesh, o.points, o.labels);
  return mesh;
}

void transform_mesh(MeshData& mesh, const Eigen::Isometry3d& T) {
  const Eigen::Matrix3f R = T.linear().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  for (const auto vh : mesh.mesh.vertices()) {
    const auto& p = mesh.mesh.point(vh);
    const Eigen::Vector3f q = R * Eigen::Vector3f(p[0], p[1], p[2]) + t;
    mesh.mesh.set_point(vh, {q.x(), q.y(), q.z()});
  }
  mesh.update_normals();
}

// Camera frame (x right, y down, z forward) to y up with the person facing +z: a half turn
// about x, then the mesh's bounding box centred in x and z.
Eigen::Isometry3d output_frame(const MeshData& mesh_in_common) {
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
  for (const auto vh : mesh_in_common.mesh.vertices()) {
    const auto& p = mesh_in_common.mesh.point(vh);
    const Eigen::Vector3d q = flip * Eigen::Vector3d(p[0], p[1], p[2]);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
  centre.translation() = Eigen::Vector3d(-0.5 * (lo.x() + hi.x()), 0, -0.5 * (lo.z() + hi.z()));
  return centre * flip;
}

void fill_truth(ScanReport& report, const MeshData& mesh, const Eigen::Isometry3d& output_to_truth,
                const TofTruth& truth, bool naive) {
  const SurfaceError e = surface_error(mesh, output_to_truth, truth.surface);
  auto& mean = naive ? report.naive_gt_mean_cm : report.gt_mean_cm;
  auto& p95 = naive ? report.naive_gt_p95_cm : report.gt_p95_cm;
  auto& hair_mean = naive ? report.naive_gt_hair_mean_cm : report.gt_hair_mean_cm;
  auto& hair_p95 = naive ? report.naive_gt_hair_p95_cm : report.gt_hair_p95_cm;
  mean = 100 * e.all.mean_m;
  p95 = 100 * e.all.p95_m;
  hair_mean = 100 * e.hair.mean_m;
  hair_p95 = 100 * e.hair.p95_m;
}

// The temporal average mesh and hair region of every view, in parallel; the first error is
// reported once all are done.
void average_views(const TofCapture& capture, ScanResult* result) {
  const std::size_t r = capture.views.size();
  result->views.resize(r);
  std::vector<std::string> errors(r);
  tbb::parallel_for(std::size_t(0), r, [&](std::size_t v) {
    try {
      result->views[v] = average_view_mesh(capture.views[v]);
      label_hair_region(result->views[v]);
    } catch (const std::invalid_argument& e) {
      errors[v] = e.what();
    }
  });
  for (const std::string& e : errors)
    if (!e.empty()) throw std::invalid_argument(e);
}

// The views that take part in the refinement, with their meshes and poses.
struct RegisteredViews {
  std::vector<std::size_t> used;
  std::vector<ViewMesh> meshes;
  std::vector<Eigen::Isometry3d> poses;
};

// Rigid registration on the non-hair surface; views left out are reported, and at least two
// must remain.
RegisteredViews register_capture(const TofCapture& capture, const ScanOptions& options,
                                 ScanResult* result) {
  ScanReport& report = result->report;
  MultiviewOptions mv;
  mv.turn_step = options.turn_step_rad;
  const MultiviewResult reg = register_views(result->views, mv);
  result->registered = reg.registered;
  for (const UnregisteredView& u : reg.unregistered) {
    report.excluded_views.push_back(u.view);
    report.warnings.push_back(capture.views[static_cast<std::size_t>(u.view)].name +
                              " left out: " + u.reason);
  }
  RegisteredViews rv;
  for (std::size_t v = 0; v < capture.views.size(); ++v)
    if (reg.registered[v]) rv.used.push_back(v);
  if (rv.used.size() < 2)
    throw std::runtime_error("scan: only " + std::to_string(rv.used.size()) +
                             " view(s) could be registered");
  result->initial_poses = reg.camera_to_common;
  for (std::size_t v : rv.used) {
    rv.meshes.push_back(result->views[v]);
    rv.poses.push_back(reg.camera_to_common[v]);
  }
  report.eps_before_cm = 100 * correspondence_epsilon(rv.meshes, rv.poses);
  return rv;
}

// The energy of eq. 1-6 alternated with ICP: each iteration moves the points with the poses
// fixed, then each view's pose (but the first) onto all the others with the meshes fixed; it
// stops once a step barely lowers its own energy.
void refine_views(const ScanOptions& options, const ScanProgress* progress, Stages& stages,
                  RegisteredViews* rv, ScanReport* report) {
  std::vector<ViewMesh>& meshes = rv->meshes;
  std::vector<Eigen::Isometry3d>& poses = rv->poses;
  DetailEnergySolver solver(meshes);
  CorrespondenceOptions corr;
  corr.max_distance = 0.03f;
  corr.max_normal_angle = 0.8f;
  IcpOptions icp;
  icp.correspondence.max_distance = 0.02f;
  icp.max_iterations = 10;
  const int n = options.max_refine_iterations;
  for (int k = 0; k < n; ++k) {
    stages.check_cancel();
    const int ramp = std::clamp(options.ramp_iterations, 1, n);
    const DetailWeights w = detail_energy_schedule(std::min(k, ramp - 1), ramp);
    const std::vector<ViewCorrespondences> pairs = all_correspondences(meshes, poses, corr, 100);
    std::vector<std::vector<Eigen::Vector3f>> current(meshes.size());
    for (std::size_t v = 0; v < meshes.size(); ++v) current[v] = meshes[v].points;
    const DetailEnergyResult step = solver.solve(current, poses, pairs, w.alpha, w.beta);
    for (std::size_t v = 0; v < meshes.size(); ++v) {
      meshes[v].points = step.points[v];
      update_normals(meshes[v]);
    }
    stages.check_cancel();
    for (std::size_t v = 1; v < meshes.size(); ++v) {
      const ViewMesh others = merge_others(meshes, poses, v);
      const MeshPointIndex index(others, Eigen::Isometry3d::Identity());
      const IcpResult moved = icp_point_to_plane(meshes[v], poses[v], index, icp);
      if (moved.pairs >= icp.min_pairs) poses[v] = moved.source_to_common;
    }
    report->energy_per_iteration.push_back(step.after.total);
    report->eps_per_iteration_cm.push_back(100 * correspondence_epsilon(meshes, poses));
    if (progress && progress->on_iteration) progress->on_iteration(report->eps_per_iteration_cm);
    stages.report(static_cast<double>(k + 1) / n);
    const double before = step.before.total;
    if (k > 0 && before > 0 && (before - step.after.total) < options.min_relative_decrease * before)
      break;
  }
  report->eps_after_cm = report->eps_per_iteration_cm.empty() ? report->eps_before_cm
                                                              : report->eps_per_iteration_cm.back();
}

// Errors to the capture's truth of the scan's mesh and, with options.baseline, of the mesh the
// registered views give without refinement.
void evaluate_against_truth(const TofCapture& capture, const ScanOptions& options,
                            const RegisteredViews& rv, Stages& stages, ScanResult* result) {
  ScanReport& report = result->report;
  const Eigen::Isometry3d output_to_truth =
      capture.truth->world_to_camera.front().inverse() * result->common_to_output.inverse();
  stages.begin("evaluate");
  fill_truth(report, result->mesh, output_to_truth, *capture.truth, false);
  stages.end();
  if (!options.baseline) return;
  stages.begin("baseline");
  std::vector<ViewMesh> naive;
  std::vector<Eigen::Isometry3d> naive_poses;
  for (std::size_t v : rv.used) {
    naive.push_back(result->views[v]);
    naive_poses.push_back(result->initial_poses[v]);
  }
  MeshData baseline = reconstruct(oriented_points(naive, naive_poses), options, stages.cancel());
  transform_mesh(baseline, result->common_to_output);
  fill_truth(report, baseline, output_to_truth, *capture.truth, true);
  stages.end();
}

}  // namespace

ScanResult run_scan(const TofCapture& capture, const ScanOptions& options,
                    const ScanProgress* progress) {
  if (capture.views.size() < 2)
    throw std::invalid_argument("scan: " + std::to_string(capture.views.size()) +
                                " views; at least two are needed");
  if (options.max_refine_iterations < 0 || options.max_refine_iterations > 100)
    throw std::invalid_argument("scan: refinement iterations must be in 0..100");
  ScanResult result;
  ScanReport& report = result.report;
  Stages stages(report, progress);
  const auto start = Clock::now();

  stages.begin("average");
  average_views(capture, &result);
  stages.end();

  stages.begin("register");
  RegisteredViews rv = register_capture(capture, options, &result);
  stages.end();

  stages.begin("refine");
  refine_views(options, progress, stages, &rv, &report);
  result.refined = result.views;
  result.final_poses = result.initial_poses;
  for (std::size_t i = 0; i < rv.used.size(); ++i) {
    result.refined[rv.used[i]] = rv.meshes[i];
    result.final_poses[rv.used[i]] = rv.poses[i];
  }
  stages.end();

  // One closed mesh, labelled.
  stages.begin("poisson");
  result.mesh = reconstruct(oriented_points(rv.meshes, rv.poses), options, stages.cancel());
  stages.end();
  result.common_to_output = output_frame(result.mesh);
  transform_mesh(result.mesh, result.common_to_output);
  report.seconds_total = seconds_since(start);

  if (capture.truth && !capture.truth->world_to_camera.empty())
    evaluate_against_truth(capture, options, rv, stages, &result);
  return result;
}

}  // namespace ss::scan
