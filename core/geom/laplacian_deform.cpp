#include "core/geom/laplacian_deform.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <stdexcept>
#include <string>

namespace ss::geom {

namespace {

using SparseMatrix = Eigen::SparseMatrix<double>;

// Pull of every vertex towards its own position: removes the translation null space of each
// component (a component without targets stays where it is) without a visible effect elsewhere.
constexpr double kAnchorWeight = 1e-8;

// Uniform Laplacian: row i is x_i minus the mean of its one-ring (isolated vertices: zero row).
SparseMatrix uniform_laplacian(const TriMesh& mesh) {
  const int n = static_cast<int>(mesh.n_vertices());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(static_cast<std::size_t>(n) * 7);
  for (const auto v : mesh.vertices()) {
    const int valence = static_cast<int>(mesh.valence(v));
    if (valence == 0) continue;
    entries.emplace_back(v.idx(), v.idx(), 1.0);
    for (const auto w : mesh.vv_range(v)) entries.emplace_back(v.idx(), w.idx(), -1.0 / valence);
  }
  SparseMatrix l(n, n);
  l.setFromTriplets(entries.begin(), entries.end());
  return l;
}

void check_targets(const TriMesh& mesh, const std::vector<DeformTarget>& targets,
                   double stiffness) {
  if (!(stiffness > 0) || !std::isfinite(stiffness))
    throw std::invalid_argument("laplacian_deform: stiffness must be finite and positive");
  for (const DeformTarget& t : targets) {
    if (t.vertex < 0 || static_cast<std::size_t>(t.vertex) >= mesh.n_vertices())
      throw std::invalid_argument("laplacian_deform: target vertex " + std::to_string(t.vertex) +
                                  " out of range");
    if (!t.position.allFinite() || !(t.weight > 0) || !std::isfinite(t.weight))
      throw std::invalid_argument("laplacian_deform: target of vertex " + std::to_string(t.vertex) +
                                  " is not finite or has weight <= 0");
  }
}

}  // namespace

std::vector<Eigen::Vector3f> laplacian_deform(const TriMesh& mesh,
                                              const std::vector<DeformTarget>& targets,
                                              double stiffness) {
  check_targets(mesh, targets, stiffness);
  const int n = static_cast<int>(mesh.n_vertices());
  Eigen::MatrixX3d x0(n, 3);
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    x0.row(v.idx()) << p[0], p[1], p[2];
  }
  const SparseMatrix l = uniform_laplacian(mesh);
  const SparseMatrix ltl = SparseMatrix(l.transpose() * l) * stiffness;
  Eigen::VectorXd w = Eigen::VectorXd::Constant(n, kAnchorWeight);
  Eigen::MatrixX3d rhs = ltl * x0 + kAnchorWeight * x0;
  for (const DeformTarget& t : targets) {
    w(t.vertex) += t.weight;
    rhs.row(t.vertex) += t.weight * t.position.cast<double>().transpose();
  }
  SparseMatrix a = ltl;
  for (int i = 0; i < n; ++i) a.coeffRef(i, i) += w(i);
  Eigen::SimplicialLDLT<SparseMatrix> solver(a);
  if (solver.info() != Eigen::Success)
    throw std::runtime_error("laplacian_deform: the factorisation failed");
  const Eigen::MatrixX3d x = solver.solve(rhs);
  if (solver.info() != Eigen::Success || !x.allFinite())
    throw std::runtime_error("laplacian_deform: the solve failed");
  std::vector<Eigen::Vector3f> out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = x.row(i).transpose().cast<float>();
  return out;
}

}  // namespace ss::geom
