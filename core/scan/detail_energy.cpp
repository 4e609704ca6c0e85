#include "core/scan/detail_energy.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

using Matrix3Xn = Eigen::Matrix<double, Eigen::Dynamic, 3>;  // one row per vertex
using SparseMatrix = Eigen::SparseMatrix<double>;

[[noreturn]] void bad(const std::string& what) {
  throw std::invalid_argument("detail energy: " + what);
}

bool finite(const Eigen::Vector3f& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z());
}

void check_poses(const std::vector<Eigen::Isometry3d>& poses, std::size_t views) {
  if (poses.size() != views)
    bad(std::to_string(poses.size()) + " poses for " + std::to_string(views) + " views");
  for (std::size_t v = 0; v < poses.size(); ++v) {
    const Eigen::Matrix4d& m = poses[v].matrix();
    if (!m.allFinite()) bad("pose of view " + std::to_string(v) + " is not finite");
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    // The energy is evaluated in each camera frame, which equals the common frame's only for
    // rigid poses.
    if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0)
      bad("pose of view " + std::to_string(v) + " is not a rotation and translation");
  }
}

void check_correspondences(const std::vector<ViewCorrespondences>& correspondences,
                           const std::vector<std::size_t>& sizes) {
  const int views = static_cast<int>(sizes.size());
  for (std::size_t c = 0; c < correspondences.size(); ++c) {
    const ViewCorrespondences& vc = correspondences[c];
    const std::string name = "correspondence set " + std::to_string(c);
    if (vc.source_view < 0 || vc.source_view >= views || vc.target_view < 0 ||
        vc.target_view >= views)
      bad(name + " names view " + std::to_string(vc.source_view) + " -> " +
          std::to_string(vc.target_view) + " of " + std::to_string(views));
    if (vc.source_view == vc.target_view)
      bad(name + " pairs view " + std::to_string(vc.source_view) + " with itself");
    const auto ns = static_cast<int>(sizes[vc.source_view]);
    const auto nt = static_cast<int>(sizes[vc.target_view]);
    for (std::size_t p = 0; p < vc.pairs.size(); ++p) {
      const Correspondence& pair = vc.pairs[p];
      if (pair.source < 0 || pair.source >= ns || pair.target < 0 || pair.target >= nt)
        bad(name + " pair " + std::to_string(p) + " (" + std::to_string(pair.source) + ", " +
            std::to_string(pair.target) + ") is out of range for views of " + std::to_string(ns) +
            " and " + std::to_string(nt) + " vertices");
    }
  }
}

void check_points(const std::vector<std::vector<Eigen::Vector3f>>& points,
                  const std::vector<std::size_t>& sizes) {
  if (points.size() != sizes.size())
    bad(std::to_string(points.size()) + " point sets for " + std::to_string(sizes.size()) +
        " views");
  for (std::size_t v = 0; v < points.size(); ++v) {
    if (points[v].size() != sizes[v])
      bad("view " + std::to_string(v) + " has " + std::to_string(points[v].size()) +
          " points, its mesh " + std::to_string(sizes[v]));
    for (std::size_t i = 0; i < points[v].size(); ++i)
      if (!finite(points[v][i]))
        bad("view " + std::to_string(v) + " vertex " + std::to_string(i) + " is not finite");
  }
}

double mean_distance(const std::vector<std::vector<Eigen::Vector3f>>& points,
                     const std::vector<Eigen::Isometry3d>& poses,
                     const std::vector<ViewCorrespondences>& correspondences) {
  double sum = 0;
  std::size_t count = 0;
  for (const ViewCorrespondences& vc : correspondences) {
    const Eigen::Isometry3d& ps = poses[vc.source_view];
    const Eigen::Isometry3d& pt = poses[vc.target_view];
    for (const Correspondence& pair : vc.pairs) {
      const Eigen::Vector3d a = ps * points[vc.source_view][pair.source].cast<double>();
      const Eigen::Vector3d b = pt * points[vc.target_view][pair.target].cast<double>();
      sum += (a - b).norm();
      ++count;
    }
  }
  return count ? sum / double(count) : 0.0;
}

// A vertex's pull to a midpoint, expressed in the vertex's own camera frame.
struct DistTerm {
  int vertex = 0;  // global index
  Eigen::Vector3d target;
};

}  // namespace

struct DetailEnergySolver::Impl {
  DetailEnergyOptions options;
  std::vector<std::size_t> sizes;    // vertices per view
  std::vector<std::size_t> offsets;  // first global index per view
  int n = 0;
  Matrix3Xn rest;                                 // the average meshes' points, camera frames
  Matrix3Xn delta;                                // their Laplacian coordinates (eq. 2)
  std::vector<std::vector<int>> rings;            // per vertex: itself, then its 1-ring, global
  std::vector<std::pair<int, int>> edges;         // undirected, global, each once
  SparseMatrix laplacian;                         // L = I - D^-1 A, block diagonal
  SparseMatrix laplacian_t;                       // L^T
  SparseMatrix pattern;                           // L^T L + K + I: the system's structure
  std::vector<double> ltl_values, spring_values;  // L^T L and K on that structure
  std::vector<int> diagonal;                      // index of entry (i, i) in the structure
  SparseMatrix system;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt;
  bool factorised = false;
  double last_alpha = -1, last_beta = -1;
  std::vector<int> last_counts;

  // T_l of eq. 4 for every vertex, fitted from the rest 1-ring to the 1-ring in `x`: the
  // similarity (rotation and uniform scale) minimising the squared residual (Umeyama 1991).
  // Vertices whose ring does not fix a rotation (fewer than three points or collinear) keep T = I.
  std::vector<Eigen::Matrix3d> fit_transforms(const Matrix3Xn& x) const {
    std::vector<Eigen::Matrix3d> transforms(n, Eigen::Matrix3d::Identity());
    tbb::parallel_for(0, n, [&](int l) {
      const std::vector<int>& ring = rings[l];
      if (ring.size() < 3) return;
      const double k = double(ring.size());
      Eigen::Vector3d ms = Eigen::Vector3d::Zero(), md = Eigen::Vector3d::Zero();
      for (int m : ring) {
        ms += rest.row(m).transpose();
        md += x.row(m).transpose();
      }
      ms /= k;
      md /= k;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      double var = 0;
      for (int m : ring) {
        const Eigen::Vector3d s = rest.row(m).transpose() - ms;
        const Eigen::Vector3d d = x.row(m).transpose() - md;
        cov += d * s.transpose();
        var += s.squaredNorm();
      }
      if (!(var > 0)) return;
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::Vector3d sv = svd.singularValues();
      if (!(sv(1) > 1e-9 * sv(0))) return;
      Eigen::Vector3d sign(1, 1, 1);
      if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) sign(2) = -1;
      const Eigen::Matrix3d rotation =
          svd.matrixU() * sign.asDiagonal() * svd.matrixV().transpose();
      const double scale = sv.dot(sign) / var;
      transforms[l] = scale * rotation;
    });
    return transforms;
  }

  DetailEnergyTerms energy(const Matrix3Xn& x, const std::vector<Eigen::Matrix3d>& transforms,
                           const std::vector<DistTerm>& dist, double alpha, double beta) const {
    DetailEnergyTerms e;
    const Matrix3Xn lx = laplacian * x;
    for (int l = 0; l < n; ++l) {
      if (rings[l].size() < 2) continue;  // an isolated vertex has no Laplacian coordinate
      e.local_feature +=
          (transforms[l] * delta.row(l).transpose() - lx.row(l).transpose()).squaredNorm();
    }
    for (const DistTerm& t : dist) e.dist += (x.row(t.vertex).transpose() - t.target).squaredNorm();
    for (const auto& [a, b] : edges) {
      Eigen::RowVector3d d = x.row(a) - x.row(b);
      if (options.spring_rest == SpringRest::Initial) d -= rest.row(a) - rest.row(b);
      e.spring += d.squaredNorm();
    }
    e.total = e.local_feature + alpha * e.dist + beta * e.spring;
    return e;
  }
};

DetailEnergySolver::DetailEnergySolver(const std::vector<ViewMesh>& views,
                                       const DetailEnergyOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  if (views.empty()) bad("no views");
  if (options.local_iterations < 1) bad("local_iterations must be at least 1");
  if (!(options.anchor_weight > 0) || !std::isfinite(options.anchor_weight))
    bad("anchor_weight must be positive and finite");
  if (!(options.tolerance >= 0) || !std::isfinite(options.tolerance))
    bad("tolerance must be non-negative and finite");
  s.options = options;

  std::size_t total = 0;
  for (std::size_t v = 0; v < views.size(); ++v) {
    s.offsets.push_back(total);
    s.sizes.push_back(views[v].points.size());
    total += views[v].points.size();
  }
  if (total > std::size_t(1) << 30) bad("too many vertices");
  s.n = static_cast<int>(total);
  s.rest.resize(s.n, 3);

  std::vector<std::vector<int>> neighbours(s.n);
  for (std::size_t v = 0; v < views.size(); ++v) {
    const ViewMesh& mesh = views[v];
    const int base = static_cast<int>(s.offsets[v]);
    const int size = static_cast<int>(mesh.points.size());
    for (int i = 0; i < size; ++i) {
      if (!finite(mesh.points[i]))
        bad("view " + std::to_string(v) + " vertex " + std::to_string(i) + " is not finite");
      s.rest.row(base + i) = mesh.points[i].cast<double>().transpose();
    }
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const std::array<int, 3>& tri = mesh.triangles[t];
      for (int k = 0; k < 3; ++k)
        if (tri[k] < 0 || tri[k] >= size)
          bad("view " + std::to_string(v) + " triangle " + std::to_string(t) + " has index " +
              std::to_string(tri[k]) + " outside 0.." + std::to_string(size - 1));
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2])
        bad("view " + std::to_string(v) + " triangle " + std::to_string(t) + " repeats a vertex");
      for (int k = 0; k < 3; ++k) {
        neighbours[base + tri[k]].push_back(base + tri[(k + 1) % 3]);
        neighbours[base + tri[k]].push_back(base + tri[(k + 2) % 3]);
      }
    }
  }

  std::vector<Eigen::Triplet<double>> lt, kt;
  s.rings.resize(s.n);
  for (int l = 0; l < s.n; ++l) {
    std::vector<int>& nb = neighbours[l];
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    s.rings[l].push_back(l);
    s.rings[l].insert(s.rings[l].end(), nb.begin(), nb.end());
    if (nb.empty()) continue;
    const double inv_d = 1.0 / double(nb.size());
    lt.emplace_back(l, l, 1.0);
    kt.emplace_back(l, l, double(nb.size()));
    for (int m : nb) {
      lt.emplace_back(l, m, -inv_d);
      kt.emplace_back(l, m, -1.0);
      if (l < m) s.edges.emplace_back(l, m);
    }
  }
  s.laplacian.resize(s.n, s.n);
  s.laplacian.setFromTriplets(lt.begin(), lt.end());
  s.laplacian_t = s.laplacian.transpose();
  s.delta = s.laplacian * s.rest;

  SparseMatrix spring(s.n, s.n);
  spring.setFromTriplets(kt.begin(), kt.end());
  SparseMatrix identity(s.n, s.n);
  identity.setIdentity();
  const SparseMatrix ltl = s.laplacian_t * s.laplacian;
  s.pattern = ltl + spring + identity;
  // Sums keep the union of structures, so each term laid on the full structure has its values
  // aligned with the system's, and the system can be refilled without touching its pattern.
  const SparseMatrix ltl_full = ltl + 0.0 * s.pattern;
  const SparseMatrix spring_full = spring + 0.0 * s.pattern;
  if (ltl_full.nonZeros() != s.pattern.nonZeros() || spring_full.nonZeros() != s.pattern.nonZeros())
    throw std::logic_error("detail energy: system structure mismatch");
  s.ltl_values.assign(ltl_full.valuePtr(), ltl_full.valuePtr() + ltl_full.nonZeros());
  s.spring_values.assign(spring_full.valuePtr(), spring_full.valuePtr() + spring_full.nonZeros());
  s.diagonal.assign(s.n, -1);
  for (int col = 0; col < s.n; ++col)
    for (SparseMatrix::InnerIterator it(s.pattern, col); it; ++it)
      if (it.row() == col) s.diagonal[col] = static_cast<int>(&it.value() - s.pattern.valuePtr());
  s.system = s.pattern;
  s.ldlt.analyzePattern(s.system);
}

DetailEnergySolver::~DetailEnergySolver() = default;

std::size_t DetailEnergySolver::view_count() const {
  return impl_->sizes.size();
}
std::size_t DetailEnergySolver::vertex_count() const {
  return std::size_t(impl_->n);
}

DetailEnergyResult DetailEnergySolver::solve(
    const std::vector<Eigen::Isometry3d>& camera_to_common,
    const std::vector<ViewCorrespondences>& correspondences, double alpha, double beta) {
  std::vector<std::vector<Eigen::Vector3f>> current(impl_->sizes.size());
  for (std::size_t v = 0; v < current.size(); ++v) {
    current[v].resize(impl_->sizes[v]);
    for (std::size_t i = 0; i < impl_->sizes[v]; ++i)
      current[v][i] = impl_->rest.row(impl_->offsets[v] + i).transpose().cast<float>();
  }
  return solve(current, camera_to_common, correspondences, alpha, beta);
}

DetailEnergyResult DetailEnergySolver::solve(
    const std::vector<std::vector<Eigen::Vector3f>>& current,
    const std::vector<Eigen::Isometry3d>& camera_to_common,
    const std::vector<ViewCorrespondences>& correspondences, double alpha, double beta) {
  Impl& s = *impl_;
  check_points(current, s.sizes);
  check_poses(camera_to_common, s.sizes.size());
  check_correspondences(correspondences, s.sizes);
  if (!std::isfinite(alpha) || alpha < 0) bad("alpha must be finite and >= 0");
  if (!std::isfinite(beta) || beta < 0) bad("beta must be finite and >= 0");

  Matrix3Xn x0(s.n, 3);
  for (std::size_t v = 0; v < current.size(); ++v)
    for (std::size_t i = 0; i < current[v].size(); ++i)
      x0.row(s.offsets[v] + i) = current[v][i].cast<double>().transpose();

  // Eq. 5: the midpoint u of each pair, taken into the source's camera frame, where the
  // source vertex is pulled. Rigid poses keep the distance the same in either frame.
  std::vector<DistTerm> dist;
  std::vector<int> counts(s.n, 0);
  Matrix3Xn pull = Matrix3Xn::Zero(s.n, 3);
  for (const ViewCorrespondences& vc : correspondences) {
    const Eigen::Isometry3d target_to_source =
        camera_to_common[vc.source_view].inverse(Eigen::Isometry) *
        camera_to_common[vc.target_view];
    for (const Correspondence& pair : vc.pairs) {
      const int a = static_cast<int>(s.offsets[vc.source_view]) + pair.source;
      const int b = static_cast<int>(s.offsets[vc.target_view]) + pair.target;
      const Eigen::Vector3d u =
          0.5 * (x0.row(a).transpose() + target_to_source * Eigen::Vector3d(x0.row(b).transpose()));
      dist.push_back({a, u});
      ++counts[a];
      pull.row(a) += u.transpose();
    }
  }

  DetailEnergyResult result;
  result.mean_distance_before = mean_distance(current, camera_to_common, correspondences);

  if (!s.factorised || alpha != s.last_alpha || beta != s.last_beta || counts != s.last_counts) {
    double* values = s.system.valuePtr();
    for (std::size_t j = 0; j < s.ltl_values.size(); ++j)
      values[j] = s.ltl_values[j] + beta * s.spring_values[j];
    for (int i = 0; i < s.n; ++i)
      values[s.diagonal[i]] += s.options.anchor_weight + alpha * counts[i];
    s.ldlt.factorize(s.system);
    s.factorised = s.ldlt.info() == Eigen::Success;
    if (!s.factorised) throw std::runtime_error("detail energy: factorisation failed");
    s.last_alpha = alpha;
    s.last_beta = beta;
    s.last_counts = counts;
    result.refactored = true;
  }

  // Right-hand side parts that stay the same across the repeated solves.
  Matrix3Xn fixed = alpha * pull + s.options.anchor_weight * x0;
  if (s.options.spring_rest == SpringRest::Initial) {
    SparseMatrix spring = s.pattern;
    for (std::size_t j = 0; j < s.spring_values.size(); ++j)
      spring.valuePtr()[j] = s.spring_values[j];
    fixed += beta * (spring * s.rest);
  }

  Matrix3Xn x = x0;
  std::vector<Eigen::Matrix3d> transforms = s.fit_transforms(x);
  result.before = s.energy(x, transforms, dist, alpha, beta);
  result.after = result.before;
  Matrix3Xn rotated(s.n, 3);
  for (int it = 0; it < s.options.local_iterations; ++it) {
    for (int l = 0; l < s.n; ++l)
      rotated.row(l) = (transforms[l] * s.delta.row(l).transpose()).transpose();
    const Matrix3Xn rhs = s.laplacian_t * rotated + fixed;
    const Matrix3Xn y = s.ldlt.solve(rhs);
    ++result.solves;
    if (!y.allFinite()) throw std::runtime_error("detail energy: the solve gave non-finite points");
    std::vector<Eigen::Matrix3d> next = s.fit_transforms(y);
    const DetailEnergyTerms e = s.energy(y, next, dist, alpha, beta);
    // Re-fitting T_l is not a descent step of eq. 1 itself, so a step that raises it is dropped.
    if (e.total > result.after.total) break;
    const double moved = (y - x).rowwise().norm().maxCoeff();
    x = y;
    transforms = std::move(next);
    result.after = e;
    if (moved <= s.options.tolerance) break;
  }

  result.points.resize(s.sizes.size());
  for (std::size_t v = 0; v < s.sizes.size(); ++v) {
    result.points[v].resize(s.sizes[v]);
    for (std::size_t i = 0; i < s.sizes[v]; ++i)
      result.points[v][i] = x.row(s.offsets[v] + i).transpose().cast<float>();
  }
  result.mean_distance_after = mean_distance(result.points, camera_to_common, correspondences);
  return result;
}

DetailWeights detail_energy_schedule(int k, int n) {
  if (n < 1) bad("schedule needs at least one iteration, got " + std::to_string(n));
  if (k < 0 || k >= n)
    bad("schedule iteration " + std::to_string(k) + " outside 0.." + std::to_string(n - 1));
  const double t = n == 1 ? 0.0 : double(k) / double(n - 1);
  return {std::pow(0.01, 1.0 - t), 1.0 - t};
}

double mean_correspondence_distance(const std::vector<std::vector<Eigen::Vector3f>>& points,
                                    const std::vector<Eigen::Isometry3d>& camera_to_common,
                                    const std::vector<ViewCorrespondences>& correspondences) {
  std::vector<std::size_t> sizes;
  for (const auto& p : points) sizes.push_back(p.size());
  check_points(points, sizes);
  check_poses(camera_to_common, points.size());
  check_correspondences(correspondences, sizes);
  return mean_distance(points, camera_to_common, correspondences);
}

}  // namespace ss::scan
