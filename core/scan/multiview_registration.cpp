#include "core/scan/multiview_registration.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

int non_hair_count(const ViewMesh& m) {
  int c = 0;
  for (std::size_t i = 0; i < m.size(); ++i) c += m.hair.empty() || !m.hair[i];
  return c;
}

// The turning axis of a view in its camera frame: non-hair centroid pushed back along z.
Eigen::Vector3d axis_point(const ViewMesh& m, double body_radius) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int k = 0;
  for (std::size_t i = 0; i < m.size(); ++i)
    if (m.hair.empty() || !m.hair[i]) {
      c += m.points[i].cast<double>();
      ++k;
    }
  if (k > 0) c /= k;
  c.z() += body_radius;
  return c;
}

// Camera k to camera j for a body that turned by `angle` about the camera y axis from view j to
// view k: x_j = R_y(-angle) (x_k - c_k) + c_j.
Eigen::Isometry3d turn_guess(const Eigen::Vector3d& c_k, const Eigen::Vector3d& c_j, double angle) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  t.translation() = c_j - t.linear() * c_k;
  return t;
}

bool acceptable(const IcpResult& r, const MultiviewOptions& o) {
  return r.pairs >= o.min_pairs && r.rms <= o.max_rms && std::isfinite(r.rms);
}

struct LinkPair {
  Eigen::Vector3d p, q, n;  // common frame
  double distance;
};

// Correspondences of link (a onto b) at the current poses, closest trim_fraction kept.
std::vector<LinkPair> link_pairs(const ViewMesh& a, const Eigen::Isometry3d& pose_a,
                                 const MeshPointIndex& b, const IcpOptions& icp,
                                 float max_distance) {
  CorrespondenceOptions search = icp.correspondence;
  search.max_distance = max_distance;
  const auto found = find_correspondences(a, pose_a, b, search);
  std::vector<LinkPair> out;
  out.reserve(found.size());
  for (const auto& c : found)
    out.push_back({pose_a * a.points[c.source].cast<double>(), b.points()[c.target].cast<double>(),
                   b.normals()[c.target].cast<double>().normalized(), double(c.distance)});
  if (icp.trim_fraction < 1.0f && !out.empty()) {
    std::vector<double> d(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) d[i] = out[i].distance;
    const std::size_t keep =
        std::max<std::size_t>(1, std::size_t(std::ceil(icp.trim_fraction * out.size())));
    std::nth_element(d.begin(), d.begin() + (keep - 1), d.end());
    const double limit = d[keep - 1];
    std::erase_if(out, [&](const LinkPair& p) { return p.distance > limit; });
  }
  return out;
}

double plane_rms(const std::vector<LinkPair>& pairs) {
  if (pairs.empty()) return 0;
  double s = 0;
  for (const auto& p : pairs) s += std::pow(p.n.dot(p.p - p.q), 2);
  return std::sqrt(s / double(pairs.size()));
}

// The order views are chained in: view k onto the last registered view before it in its
// chain. When the views go round the full turn, the second half is chained backwards from view
// 0 (the loop closure), which halves the drift a single chain accumulates and keeps the back
// views, whose non-hair surface is small, two steps nearer a well-registered neighbour. Each
// entry is (view, starts a new chain from view 0).
std::vector<std::pair<int, bool>> chain_order(int r, const MultiviewOptions& options) {
  const bool full_turn =
      r > 2 && std::abs(r * options.turn_step - 2 * M_PI) < 0.5 * std::abs(options.turn_step);
  const int forward_end = full_turn ? r / 2 : r - 1;
  std::vector<std::pair<int, bool>> order;
  for (int k = 1; k <= forward_end; ++k) order.emplace_back(k, k == 1);
  for (int k = r - 1; k > forward_end; --k) order.emplace_back(k, k == r - 1);
  return order;
}

// The best ICP fit of one view onto its anchor from the turntable guesses of either turn
// direction (only `sign_in_use` once it is known), and how far it turned from its guess.
struct TurnFit {
  IcpResult icp;
  int sign = 0;
  double turn_error = 0;
};

TurnFit best_turn_fit(const ViewMesh& mesh, const Eigen::Isometry3d& anchor_pose,
                      const Eigen::Vector3d& centre, const Eigen::Vector3d& anchor_centre,
                      int steps, int sign_in_use, const MeshPointIndex& index,
                      const MultiviewOptions& options) {
  TurnFit best;
  bool have = false;
  for (int sign : {1, -1}) {
    if (sign_in_use != 0 && sign != sign_in_use) continue;
    const double angle = sign * options.turn_step * steps;
    const Eigen::Isometry3d guess = anchor_pose * turn_guess(centre, anchor_centre, angle);
    IcpResult res = icp_point_to_plane(mesh, guess, index, options.icp);
    // ICP may slide into a mirror-like fit (a body's front onto its back); the turntable prior
    // bounds how far the result may rotate away from the guess.
    const double turn_error =
        Eigen::AngleAxisd(res.source_to_common.linear() * guess.linear().transpose()).angle();
    const bool ok = acceptable(res, options) && turn_error <= options.max_turn_error;
    const bool best_ok =
        have && acceptable(best.icp, options) && best.turn_error <= options.max_turn_error;
    // Between two acceptable fits the one with the larger overlap wins unless it is clearly
    // rougher: a wrong turn tends to slide into a small, smooth patch of contact.
    const bool wider =
        res.pairs > best.icp.pairs ? res.rms < 1.5 * best.icp.rms : 1.5 * res.rms < best.icp.rms;
    if (!have || (ok && !best_ok) || (ok == best_ok && (ok ? wider : res.rms < best.icp.rms))) {
      best.icp = res;
      best.sign = sign;
      best.turn_error = turn_error;
      have = true;
    }
  }
  return best;
}

// Pairwise chains (chain_order): each view onto its anchor, recorded in out, or left out with
// the reason. Positions count turns: view 0 is position 0 for the forward chain and position r
// for the backward one.
void chain_views(const std::vector<ViewMesh>& meshes, const std::vector<Eigen::Vector3d>& centre,
                 const MultiviewOptions& options, MultiviewResult* out) {
  const int r = int(meshes.size());
  int last = 0;  // position of the anchor
  int sign_in_use = options.turn_sign > 0 ? 1 : (options.turn_sign < 0 ? -1 : 0);
  std::unique_ptr<MeshPointIndex> index;
  for (const auto& [k, restart] : chain_order(r, options)) {
    if (restart) {
      last = k == 1 ? 0 : r;
      index = std::make_unique<MeshPointIndex>(meshes[0], out->camera_to_common[0]);
    }
    const int anchor = last % r;
    if (non_hair_count(meshes[k]) < options.min_pairs) {
      out->unregistered.push_back(
          {k, "only " + std::to_string(non_hair_count(meshes[k])) + " non-hair vertices"});
      continue;
    }
    const TurnFit fit = best_turn_fit(meshes[k], out->camera_to_common[anchor], centre[k],
                                      centre[anchor], k - last, sign_in_use, *index, options);
    const IcpResult& best = fit.icp;
    if (!acceptable(best, options) || fit.turn_error > options.max_turn_error) {
      out->unregistered.push_back(
          {k, "ICP onto view " + std::to_string(anchor) + " left " + std::to_string(best.pairs) +
                  " pairs at rms " + std::to_string(best.rms * 1000) + " mm, " +
                  std::to_string(fit.turn_error * 180 / M_PI) +
                  " degrees from the turn guess (limits " + std::to_string(options.min_pairs) +
                  " pairs, " + std::to_string(options.max_rms * 1000) + " mm, " +
                  std::to_string(options.max_turn_error * 180 / M_PI) + " degrees)"});
      continue;
    }
    // The person turns one way throughout: the first registered pair, where neighbouring views
    // overlap most, decides the direction for the rest.
    if (sign_in_use == 0) sign_in_use = fit.sign;
    out->camera_to_common[k] = best.source_to_common;
    out->registered[k] = 1;
    out->pairwise.push_back({k, anchor, best.rms, best.pairs});
    last = k;
    index = std::make_unique<MeshPointIndex>(meshes[k], out->camera_to_common[k]);
  }
  index.reset();
  std::sort(out->unregistered.begin(), out->unregistered.end(),
            [](const UnregisteredView& a, const UnregisteredView& b) { return a.view < b.view; });
}

// The point-to-plane normal equations of all links for the poses of views[1..] (6 unknowns
// each, view 0 fixed), linearised about c with Huber weights; false when no link has enough
// pairs.
bool link_normal_equations(const std::vector<std::pair<int, int>>& links,
                           const std::vector<std::vector<LinkPair>>& all, const Eigen::Vector3d& c,
                           const MultiviewOptions& options, Eigen::MatrixXd* A,
                           Eigen::VectorXd* rhs) {
  int used = 0;
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (int(all[l].size()) < options.min_pairs) continue;
    ++used;
    const auto [a, b] = links[l];
    // Block offsets; view 0 (position 0) is fixed and has none.
    const int oa = 6 * (a - 1), ob = 6 * (b - 1);
    for (const LinkPair& p : all[l]) {
      const double res = p.n.dot(p.p - p.q);
      const double delta = options.icp.huber_delta;
      const double w = std::abs(res) <= delta ? 1.0 : delta / std::abs(res);
      Eigen::Matrix<double, 6, 1> ja, jb;
      ja << (p.p - c).cross(p.n), p.n;
      jb << -(p.q - c).cross(p.n), -p.n;
      if (a > 0) {
        A->block<6, 6>(oa, oa) += w * ja * ja.transpose();
        rhs->segment<6>(oa) -= w * res * ja;
      }
      if (b > 0) {
        A->block<6, 6>(ob, ob) += w * jb * jb.transpose();
        rhs->segment<6>(ob) -= w * res * jb;
      }
      if (a > 0 && b > 0) {
        A->block<6, 6>(oa, ob) += w * ja * jb.transpose();
        A->block<6, 6>(ob, oa) += w * jb * ja.transpose();
      }
    }
  }
  return used > 0;
}

// Applies the solved steps (rotation about c, translation) to the poses of views[1..]; true once
// every step is within the ICP tolerances.
bool apply_pose_steps(const Eigen::VectorXd& x, const Eigen::Vector3d& c,
                      const std::vector<int>& views, const MultiviewOptions& options,
                      MultiviewResult* out) {
  const int m = int(views.size());
  double largest_angle = 0, largest_shift = 0;
  for (int a = 1; a < m; ++a) {
    const Eigen::Vector3d omega = x.segment<3>(6 * (a - 1));
    const Eigen::Vector3d t = x.segment<3>(6 * (a - 1) + 3);
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    const double angle = omega.norm();
    if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    step.translation() = c - step.linear() * c + t;
    Eigen::Isometry3d& pose = out->camera_to_common[views[a]];
    pose = step * pose;
    pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
    largest_angle = std::max(largest_angle, angle);
    largest_shift = std::max(largest_shift, t.norm());
  }
  return largest_angle < options.icp.rotation_tolerance &&
         largest_shift < options.icp.translation_tolerance;
}

// Global refinement over the registered views, view 0 fixed: Gauss-Newton on the point-to-plane
// distances between each view and its options.global_neighbours nearest in turn order; the
// links' final fits are recorded in out->global.
void refine_globally(const std::vector<ViewMesh>& meshes,
                     const std::vector<Eigen::Vector3d>& centre, const MultiviewOptions& options,
                     MultiviewResult* out) {
  const int r = int(meshes.size());
  std::vector<int> views;
  for (int k = 0; k < r; ++k)
    if (out->registered[k]) views.push_back(k);
  const int m = int(views.size());
  std::vector<std::pair<int, int>> links;  // positions in `views`: (source, target)
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < a; ++b) {
      const int gap = std::min(a - b, m - (a - b));
      if (gap <= options.global_neighbours) links.emplace_back(a, b);
    }
  const float radius = std::max(options.icp.min_distance, float(3 * options.max_rms));
  auto evaluate = [&](bool record) {
    std::vector<std::unique_ptr<MeshPointIndex>> idx(m);
    for (int a = 0; a < m; ++a)
      idx[a] = std::make_unique<MeshPointIndex>(meshes[views[a]], out->camera_to_common[views[a]]);
    std::vector<std::vector<LinkPair>> all(links.size());
    for (std::size_t l = 0; l < links.size(); ++l) {
      const auto [a, b] = links[l];
      all[l] = link_pairs(meshes[views[a]], out->camera_to_common[views[a]], *idx[b], options.icp,
                          radius);
      if (record && int(all[l].size()) >= options.min_pairs)
        out->global.push_back({views[a], views[b], plane_rms(all[l]), int(all[l].size())});
    }
    return all;
  };
  if (m <= 1) return;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k : views) c += out->camera_to_common[k] * centre[k];
  c /= m;
  const int unknowns = 6 * (m - 1);
  for (int it = 0; it < options.global_iterations; ++it) {
    const auto all = evaluate(false);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(unknowns, unknowns);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(unknowns);
    if (!link_normal_equations(links, all, c, options, &A, &rhs)) break;
    A.diagonal().array() += 1e-9 * std::max(1.0, A.trace());
    const Eigen::VectorXd x = A.ldlt().solve(rhs);
    if (!x.allFinite()) break;
    const bool converged = apply_pose_steps(x, c, views, options, out);
    out->global_iterations = it + 1;
    if (converged) break;
  }
  evaluate(true);
}

}  // namespace

MultiviewResult register_views(const std::vector<ViewMesh>& meshes,
                               const MultiviewOptions& options) {
  const int r = int(meshes.size());
  if (r == 0) throw std::invalid_argument("multiview registration: no views");
  if (non_hair_count(meshes[0]) < options.min_pairs)
    throw std::invalid_argument(
        "multiview registration: view 0 has " + std::to_string(non_hair_count(meshes[0])) +
        " non-hair vertices, fewer than min_pairs = " + std::to_string(options.min_pairs));
  MultiviewResult out;
  out.camera_to_common.assign(r, Eigen::Isometry3d::Identity());
  out.registered.assign(r, 0);
  out.registered[0] = 1;
  std::vector<Eigen::Vector3d> centre(r);
  for (int k = 0; k < r; ++k) centre[k] = axis_point(meshes[k], options.body_radius);
  chain_views(meshes, centre, options, &out);
  refine_globally(meshes, centre, options, &out);
  return out;
}

double correspondence_epsilon(const std::vector<ViewMesh>& meshes,
                              const std::vector<Eigen::Isometry3d>& camera_to_common,
                              const EpsilonOptions& options) {
  if (meshes.size() != camera_to_common.size())
    throw std::invalid_argument("correspondence epsilon: " + std::to_string(meshes.size()) +
                                " meshes but " + std::to_string(camera_to_common.size()) +
                                " poses");
  const std::size_t r = meshes.size();
  std::vector<std::unique_ptr<MeshPointIndex>> idx(r);
  for (std::size_t j = 0; j < r; ++j)
    idx[j] = std::make_unique<MeshPointIndex>(meshes[j], camera_to_common[j]);
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < r; ++i)
    for (std::size_t j = 0; j < r; ++j) {
      if (i == j) continue;
      const auto pairs =
          find_correspondences(meshes[i], camera_to_common[i], *idx[j], options.correspondence);
      if (int(pairs.size()) < options.min_pairs) continue;
      for (const auto& c : pairs) sum += c.distance;
      count += pairs.size();
    }
  return count ? sum / double(count) : 0.0;
}

}  // namespace ss::scan
