#include "render/strand_geometry.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace ss {

std::size_t StrandGeometry::strands_for(float fraction) const {
  if (index_prefix.size() <= 1) return 0;
  const std::size_t strands = index_prefix.size() - 1;
  if (!(fraction > 0.f)) fraction = 0.f;
  const auto k = static_cast<std::size_t>(std::ceil(std::min(fraction, 1.f) * strands));
  return std::clamp<std::size_t>(k, 1, strands);
}

std::vector<std::uint32_t> strand_draw_order(const StrandSetData& strands, std::uint64_t seed) {
  const std::size_t n_strands = strands.strand_count();
  // A fixed pseudo-random permutation (splitmix64 keys) spreads every prefix over the whole head.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n_strands);
  for (std::size_t s = 0; s < n_strands; ++s) {
    std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (s + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    keyed[s] = {z ^ (z >> 31), static_cast<std::uint32_t>(s)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order;
  order.reserve(n_strands);
  for (const auto& [key, s] : keyed)
    if (strands.offsets[s + 1] - strands.offsets[s] >= 2) order.push_back(s);
  return order;
}

namespace {

void fill_strand_vertices(const StrandSetData& strands, std::size_t s, bool has_colors,
                          const float default_color[3], StrandVertex* out) {
  const std::uint32_t begin = strands.offsets[s], end = strands.offsets[s + 1];
  const std::uint32_t n = end - begin;
  for (std::uint32_t i = begin; i < end; ++i) {
    StrandVertex& v = out[i];
    const auto p = strands.positions.row(i);
    v.position[0] = p.x(), v.position[1] = p.y(), v.position[2] = p.z();
    Eigen::Vector3f t = Eigen::Vector3f::UnitY();
    if (n > 1) {
      const std::uint32_t a = (i + 1 < end) ? i : i - 1;
      t = (strands.positions.row(a + 1) - strands.positions.row(a)).transpose();
      const float len = t.norm();
      t = len > 0.f ? Eigen::Vector3f(t / len) : Eigen::Vector3f::UnitY();
    }
    v.tangent[0] = t.x(), v.tangent[1] = t.y(), v.tangent[2] = t.z();
    v.param = n > 1 ? static_cast<float>(i - begin) / static_cast<float>(n - 1) : 0.f;
    for (int c = 0; c < 3; ++c) v.color[c] = has_colors ? strands.colors(i, c) : default_color[c];
  }
}

}  // namespace

StrandGeometry build_strand_geometry(const StrandSetData& strands, const float default_color[3],
                                     std::uint64_t seed) {
  StrandGeometry g;
  const std::size_t n_strands = strands.strand_count();
  const std::size_t n_points = strands.point_count();
  g.vertices.resize(n_points);
  const bool has_colors = strands.colors.rows() == static_cast<Eigen::Index>(n_points);
  // Strands are independent: built in parallel, which also spreads the first touch of the
  // array's pages over the threads.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_strands, 1024), [&](const auto& range) {
    for (std::size_t s = range.begin(); s != range.end(); ++s)
      fill_strand_vertices(strands, s, has_colors, default_color, g.vertices.data());
  });
  g.strip_indices.reserve(n_points + n_strands);
  g.index_prefix.reserve(n_strands + 1);
  g.segment_prefix.reserve(n_strands + 1);
  g.index_prefix.push_back(0);
  g.segment_prefix.push_back(0);
  std::uint32_t segments = 0;
  for (const std::uint32_t s : strand_draw_order(strands, seed)) {
    const std::uint32_t begin = strands.offsets[s], end = strands.offsets[s + 1];
    for (std::uint32_t i = begin; i < end; ++i) g.strip_indices.push_back(i);
    g.strip_indices.push_back(kStripRestart);
    segments += end - begin - 1;
    g.index_prefix.push_back(static_cast<std::uint32_t>(g.strip_indices.size()));
    g.segment_prefix.push_back(segments);
  }
  return g;
}

}  // namespace ss
