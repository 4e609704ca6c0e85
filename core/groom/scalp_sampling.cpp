#include "core/groom/scalp_sampling.hpp"

#include "core/memory/huge_pages.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace ss::groom {

namespace {

using Vec3 = Eigen::Vector3f;

constexpr std::uint64_t kStreamBase = 0x5ca1900000000000ull;

struct Scalp {
  std::vector<int> face;           // mesh face index
  std::vector<Vec3> p, n;          // 3 per face: corners and their normals
  std::vector<double> cumulative;  // running area, one per face
};

Scalp collect(const MeshData& data, RegionLabel label) {
  const TriMesh& mesh = data.mesh;
  const bool normals = mesh.has_vertex_normals();
  const auto want = static_cast<std::uint8_t>(label);
  Scalp out;
  double total = 0;
  for (const auto fh : mesh.faces()) {
    Vec3 p[3], n[3];
    int a = 0;
    bool in = true;
    for (const auto vh : mesh.fv_range(fh)) {
      if (a == 3) break;
      if (data.labels[static_cast<std::size_t>(vh.idx())] != want) in = false;
      const auto& q = mesh.point(vh);
      p[a] = Vec3(q[0], q[1], q[2]);
      if (normals) {
        const auto& m = mesh.normal(vh);
        n[a] = Vec3(m[0], m[1], m[2]);
      }
      ++a;
    }
    if (!in || a != 3) continue;
    const Vec3 c = (p[1] - p[0]).cross(p[2] - p[0]);
    const float area2 = c.norm();
    if (!(area2 > 0) || !std::isfinite(area2)) continue;
    for (int k = 0; k < 3; ++k) {
      if (!normals || !n[k].allFinite() || !(n[k].norm() > 0.5f)) n[k] = c / area2;
      out.p.push_back(p[k]);
      out.n.push_back(n[k].normalized());
    }
    out.face.push_back(fh.idx());
    total += 0.5 * static_cast<double>(area2);
    out.cumulative.push_back(total);
  }
  return out;
}

struct Cloud {
  std::vector<float> pos;  // xyz per candidate
};

// Max-heap of candidates by weight (ties: the higher index first). Entries carry their weight,
// so comparisons touch the heap array only; positions allow lowering a weight in place.
class EliminationHeap {
 public:
  explicit EliminationHeap(const std::vector<float>& w) : heap_(w.size()), pos_(w.size()) {
    for (std::size_t i = 0; i < heap_.size(); ++i) heap_[i] = {w[i], static_cast<std::uint32_t>(i)};
    for (std::size_t i = 0; i < pos_.size(); ++i) pos_[i] = static_cast<std::uint32_t>(i);
    for (std::size_t i = heap_.size() / 2; i-- > 0;) sift_down(i);
  }
  std::uint32_t pop() {
    const std::uint32_t top = heap_[0].item;
    heap_[0] = heap_.back();
    pos_[heap_[0].item] = 0;
    heap_.pop_back();
    if (!heap_.empty()) sift_down(0);
    return top;
  }
  // Lowers the weight of `item` (still in the heap) by `amount`.
  void lower(std::uint32_t item, float amount) {
    const std::uint32_t at = pos_[item];
    heap_[at].w -= amount;
    sift_down(at);
  }

 private:
  struct Entry {
    float w;
    std::uint32_t item;
  };
  static bool above(const Entry& a, const Entry& b) {
    return a.w > b.w || (a.w == b.w && a.item > b.item);
  }
  void sift_down(std::size_t i) {
    const std::size_t n = heap_.size();
    const Entry e = heap_[i];
    for (;;) {
      std::size_t c = 2 * i + 1;
      if (c >= n) break;
      if (c + 1 < n && above(heap_[c + 1], heap_[c])) ++c;
      if (!above(heap_[c], e)) break;
      heap_[i] = heap_[c];
      pos_[heap_[i].item] = static_cast<std::uint32_t>(i);
      i = c;
    }
    heap_[i] = e;
    pos_[e.item] = static_cast<std::uint32_t>(i);
  }

  std::vector<Entry> heap_;
  std::vector<std::uint32_t> pos_;
};

// sample_scalp's argument checks.
void check_sampling_args(const MeshData& mesh, std::size_t count,
                         const ScalpSamplingOptions& options) {
  if (count == 0 || count > 4'000'000)
    throw std::invalid_argument("sample_scalp: root count " + std::to_string(count) +
                                " outside [1, 4000000]");
  if (!std::isfinite(options.candidate_ratio) || options.candidate_ratio < 1.0f ||
      options.candidate_ratio > 64.0f)
    throw std::invalid_argument("sample_scalp: candidate_ratio must be in [1, 64]");
  if (!mesh.has_labels())
    throw std::invalid_argument("sample_scalp: the mesh has no per-vertex region labels");
}

// The M candidate roots: their face, barycentric weights and position.
struct Candidates {
  std::vector<std::int32_t> face;
  std::vector<Vec3> w;
  Cloud cloud;
};

// Candidate c draws from its own slice of the cumulative area, from a stream of its own (apart
// from those grow_hairstyle draws its roots from), so the draw does not depend on the threads.
Candidates draw_candidates(const Scalp& scalp, std::size_t M, std::uint64_t seed) {
  const double area = scalp.cumulative.back();
  Candidates cand;
  cand.face.resize(M);
  cand.w.resize(M);
  cand.cloud.pos.resize(3 * M);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, M, 1024), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      synthetic::Rng rng(seed, kStreamBase + static_cast<std::uint64_t>(c));
      const double u =
          (static_cast<double>(c) + rng.uniform_double()) / static_cast<double>(M) * area;
      const std::size_t f = std::min<std::size_t>(
          static_cast<std::size_t>(
              std::upper_bound(scalp.cumulative.begin(), scalp.cumulative.end(), u) -
              scalp.cumulative.begin()),
          scalp.cumulative.size() - 1);
      const float r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
      const Vec3 w(1.0f - r1, r1 * (1.0f - r2), r1 * r2);
      cand.face[c] = static_cast<std::int32_t>(f);
      cand.w[c] = w;
      const Vec3 p =
          w.x() * scalp.p[3 * f] + w.y() * scalp.p[3 * f + 1] + w.z() * scalp.p[3 * f + 2];
      cand.cloud.pos[3 * c] = p.x();
      cand.cloud.pos[3 * c + 1] = p.y();
      cand.cloud.pos[3 * c + 2] = p.z();
    }
  });
  return cand;
}

// The candidates sorted by cells of the reach, so that the three cells along x of each
// neighbouring row form one run of the sorted array; candidates are numbered in that order from
// here on (neighbours sit close in memory) and map back through sorted[q].second.
struct CellSorted {
  std::int64_t dims[3];
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted;
  std::vector<std::uint64_t> keys;
  std::vector<float> xyz;
  std::vector<std::int64_t> cells;

  std::uint64_t key_of(std::int64_t x, std::int64_t y, std::int64_t z) const {
    return static_cast<std::uint64_t>(x + dims[0] * (y + dims[1] * z));
  }
};

CellSorted sort_by_cell(const Cloud& cloud, std::size_t M, double reach) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (std::size_t c = 0; c < M; ++c) {
    const Vec3 p(cloud.pos[3 * c], cloud.pos[3 * c + 1], cloud.pos[3 * c + 2]);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Cells at least the reach wide (so neighbours are within one cell), grown when the box
  // would need more cells than a 64-bit key can number (a few tiny faces far apart).
  CellSorted cs;
  double cell = reach;
  for (;;) {
    double total = 1;
    for (int d = 0; d < 3; ++d) {
      const double n = std::floor(static_cast<double>(hi[d] - lo[d]) / cell) + 1;
      total *= n;
      cs.dims[d] = static_cast<std::int64_t>(std::min(n, 1e18));
    }
    if (total < 1e18) break;
    cell *= 2;
  }
  const auto cell_of = [&](std::size_t c, int d) {
    return std::clamp<std::int64_t>(
        static_cast<std::int64_t>((cloud.pos[3 * c + d] - lo[d]) / cell), 0, cs.dims[d] - 1);
  };
  cs.sorted.resize(M);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, M, 4096), [&](const auto& r) {
    for (std::size_t c = r.begin(); c < r.end(); ++c)
      cs.sorted[c] = {cs.key_of(cell_of(c, 0), cell_of(c, 1), cell_of(c, 2)),
                      static_cast<std::uint32_t>(c)};
  });
  tbb::parallel_sort(cs.sorted.begin(), cs.sorted.end());
  cs.keys.resize(M);
  cs.xyz.resize(3 * M);
  cs.cells.resize(3 * M);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, M, 4096), [&](const auto& r) {
    for (std::size_t q = r.begin(); q < r.end(); ++q) {
      cs.keys[q] = cs.sorted[q].first;
      for (int d = 0; d < 3; ++d) {
        cs.xyz[3 * q + d] = cloud.pos[3 * cs.sorted[q].second + d];
        cs.cells[3 * q + d] = cell_of(cs.sorted[q].second, d);
      }
    }
  });
  return cs;
}

// Every candidate's neighbours within the reach (id, weight), sorted by id, in one array:
// candidate q's at pairs[first[q] .. first[q + 1]); w[q] the sum of its weights.
struct Neighbours {
  std::vector<std::size_t> first;
  std::vector<std::pair<std::uint32_t, float>> pairs;
  std::vector<float> w;
};

// Two passes over blocks of candidates: count, then fill. Within a block the queries advance
// through the sorted array, so each neighbouring row of cells keeps a cursor that only moves
// forward (a row's first key grows with the query's key).
template <typename Weight>
Neighbours neighbour_lists(const CellSorted& cs, std::size_t M, double reach, Weight&& weight) {
  const std::int64_t* dims = cs.dims;
  const std::vector<std::uint64_t>& keys = cs.keys;
  const std::vector<float>& xyz = cs.xyz;
  const std::vector<std::int64_t>& cells = cs.cells;
  constexpr std::size_t kBlock = 2048;
  const std::size_t blocks = (M + kBlock - 1) / kBlock;
  const float reach2 = static_cast<float>(reach * reach);
  std::vector<std::uint32_t> degree(M);
  Neighbours nb;
  nb.first.assign(M + 1, 0);
  const auto visit_block = [&](std::size_t b, auto&& emit) {
    std::size_t cursor[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
    std::uint64_t last[9];
    bool started[9] = {false, false, false, false, false, false, false, false, false};
    std::vector<std::pair<std::uint32_t, float>> found;
    for (std::size_t q = b * kBlock; q < std::min(M, (b + 1) * kBlock); ++q) {
      const float px = xyz[3 * q], py = xyz[3 * q + 1], pz = xyz[3 * q + 2];
      const std::int64_t x = cells[3 * q], y = cells[3 * q + 1], z = cells[3 * q + 2];
      found.clear();
      int row = 0;
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy, ++row) {
          const std::int64_t yy = y + dy, zz = z + dz;
          if (yy < 0 || zz < 0 || yy >= dims[1] || zz >= dims[2]) continue;
          const std::uint64_t k0 = cs.key_of(std::max<std::int64_t>(x - 1, 0), yy, zz);
          const std::uint64_t k1 = cs.key_of(std::min(x + 1, dims[0] - 1), yy, zz);
          std::size_t& t = cursor[row];
          if (!started[row] || k0 < last[row])
            t = static_cast<std::size_t>(std::lower_bound(keys.begin(), keys.end(), k0) -
                                         keys.begin());
          started[row] = true;
          last[row] = k0;
          while (t < M && keys[t] < k0) ++t;
          for (std::size_t u = t; u < M && keys[u] <= k1; ++u) {
            if (u == q) continue;
            const float dx = xyz[3 * u] - px, dy2 = xyz[3 * u + 1] - py, dz2 = xyz[3 * u + 2] - pz;
            const float d2 = dx * dx + dy2 * dy2 + dz2 * dz2;
            if (d2 < reach2) found.emplace_back(static_cast<std::uint32_t>(u), d2);
          }
        }
      emit(q, found);
    }
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const auto& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b)
      visit_block(b, [&](std::size_t q, const auto& found) {
        degree[q] = static_cast<std::uint32_t>(found.size());
      });
  });
  for (std::size_t q = 0; q < M; ++q) nb.first[q + 1] = nb.first[q] + degree[q];
  nb.pairs.resize(nb.first[M]);
  advise_huge_pages(nb.pairs.data(), sizeof(nb.pairs[0]) * nb.pairs.size());
  nb.w.assign(M, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const auto& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b)
      visit_block(b, [&](std::size_t q, auto& found) {
        std::sort(found.begin(), found.end());
        auto* out = nb.pairs.data() + nb.first[q];
        double sum = 0;
        for (const auto& [j, d2] : found) {
          const auto wj = static_cast<float>(weight(d2));
          *out++ = {j, wj};
          sum += wj;
        }
        nb.w[q] = static_cast<float>(sum);
      });
  });
  return nb;
}

// Weighted sample elimination down to `count` of the M candidates: the most crowded candidate
// goes first, lowering its neighbours' weights. Returns the kept candidates' ids, ascending.
std::vector<std::size_t> eliminate(const Cloud& cloud, std::size_t M, std::size_t count,
                                   double area) {
  const double r_max = std::sqrt(area / (2.0 * std::sqrt(3.0) * static_cast<double>(count)));
  const double r_min =
      r_max * 0.65 * (1.0 - std::pow(static_cast<double>(count) / static_cast<double>(M), 1.5));
  const double reach = 2.0 * r_max;
  const auto weight = [&](float d2) {
    const double d = std::max(std::sqrt(static_cast<double>(d2)), r_min);
    const double t = 1.0 - d / reach;
    const double t2 = t * t, t4 = t2 * t2;
    return t4 * t4;
  };
  const CellSorted cs = sort_by_cell(cloud, M, reach);
  const Neighbours nb = neighbour_lists(cs, M, reach, weight);
  std::vector<std::uint8_t> removed(M, 0);
  EliminationHeap heap(nb.w);
  for (std::size_t alive = M; alive > count; --alive) {
    const std::uint32_t i = heap.pop();
    removed[i] = 1;
    for (std::size_t k = nb.first[i]; k < nb.first[i + 1]; ++k) {
      const std::uint32_t j = nb.pairs[k].first;
      if (!removed[j]) heap.lower(j, nb.pairs[k].second);
    }
  }
  std::vector<std::size_t> kept;
  kept.reserve(count);
  for (std::size_t q = 0; q < M; ++q)
    if (!removed[q]) kept.push_back(cs.sorted[q].second);
  std::sort(kept.begin(), kept.end());
  return kept;
}

// The kept candidates as samples: position, unit interpolated normal (the face's first corner
// normal where it vanishes), barycentric weights and mesh face.
ScalpSamples kept_samples(const Scalp& scalp, const Candidates& cand,
                          const std::vector<std::size_t>& kept) {
  ScalpSamples out;
  const auto K = static_cast<Eigen::Index>(kept.size());
  out.positions.resize(K, 3);
  out.normals.resize(K, 3);
  out.barycentric.resize(K, 3);
  out.faces.resize(kept.size());
  const Cloud& cloud = cand.cloud;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const std::size_t c = kept[k];
    const std::size_t f = static_cast<std::size_t>(cand.face[c]);
    const Vec3& w = cand.w[c];
    out.positions.row(static_cast<Eigen::Index>(k)) =
        Vec3(cloud.pos[3 * c], cloud.pos[3 * c + 1], cloud.pos[3 * c + 2]).transpose();
    Vec3 n = w.x() * scalp.n[3 * f] + w.y() * scalp.n[3 * f + 1] + w.z() * scalp.n[3 * f + 2];
    const float len = n.norm();
    n = len > 1e-6f ? Vec3(n / len) : scalp.n[3 * f];
    out.normals.row(static_cast<Eigen::Index>(k)) = n.transpose();
    out.barycentric.row(static_cast<Eigen::Index>(k)) = w.transpose();
    out.faces[k] = scalp.face[f];
  }
  return out;
}

}  // namespace

double labelled_area(const MeshData& mesh, RegionLabel label) {
  if (!mesh.has_labels()) return 0.0;
  const Scalp s = collect(mesh, label);
  return s.cumulative.empty() ? 0.0 : s.cumulative.back();
}

ScalpSamples sample_scalp(const MeshData& mesh, std::size_t count,
                          const ScalpSamplingOptions& options) {
  check_sampling_args(mesh, count, options);
  const Scalp scalp = collect(mesh, options.label);
  if (scalp.cumulative.empty())
    throw std::invalid_argument(std::string("sample_scalp: no face of the mesh has all three "
                                            "corners labelled ") +
                                region_label_name(options.label));
  const double area = scalp.cumulative.back();
  const std::size_t M = std::max<std::size_t>(
      count, static_cast<std::size_t>(std::ceil(static_cast<double>(count) *
                                                static_cast<double>(options.candidate_ratio))));
  const Candidates cand = draw_candidates(scalp, M, options.seed);
  std::vector<std::size_t> kept;
  if (M == count) {
    kept.resize(M);
    for (std::size_t c = 0; c < M; ++c) kept[c] = c;
  } else {
    kept = eliminate(cand.cloud, M, count, area);
  }
  return kept_samples(scalp, cand, kept);
}

}  // namespace ss::groom
