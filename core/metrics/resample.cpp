#include "core/metrics/resample.hpp"

#include "core/memory/huge_pages.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss {

namespace {

// True when some point of strand s differs from its root, i.e. the strand has non-zero length.
bool has_extent(const StrandSetData& in, std::size_t s) {
  for (std::uint32_t i = in.offsets[s] + 1; i < in.offsets[s + 1]; ++i)
    if (in.positions.row(i) != in.positions.row(in.offsets[s])) return true;
  return false;
}

}  // namespace

StrandSetData resample_strands(const StrandSetData& in, std::uint32_t points) {
  if (points < 2)
    throw std::invalid_argument("resample_strands: need at least 2 points per strand, got " +
                                std::to_string(points));
  if (const std::string problem = in.validate(); !problem.empty())
    throw std::invalid_argument("resample_strands: invalid strand set: " + problem);
  if (!in.colors.allFinite() || !in.thickness.allFinite() || !in.root_normals.allFinite())
    throw std::invalid_argument("resample_strands: non-finite colour, thickness or root normal");

  std::vector<std::size_t> kept;
  kept.reserve(in.strand_count());
  for (std::size_t s = 0; s < in.strand_count(); ++s)
    if (in.strand_size(s) >= 2 && has_extent(in, s)) kept.push_back(s);

  // Positions are left uninitialised (every one is written below) and advised onto huge pages:
  // faulting in tens of megabytes 4 KiB at a time costs more than the resampling.
  StrandSetData out;
  out.offsets.resize(kept.size() + 1);
  for (std::size_t s = 0; s <= kept.size(); ++s)
    out.offsets[s] = static_cast<std::uint32_t>(s * points);
  out.positions.resize(static_cast<Eigen::Index>(kept.size() * points), 3);
  advise_huge_pages(out.positions.data(), sizeof(float) * 3 * kept.size() * points);
  const bool has_colors = in.colors.rows() != 0;
  const bool has_thickness = in.thickness.size() != 0;
  const bool has_normals = in.root_normals.rows() != 0;
  if (has_colors) out.colors.resize(out.positions.rows(), 3);
  if (has_thickness) out.thickness.resize(out.positions.rows());
  if (has_normals) out.root_normals.resize(static_cast<Eigen::Index>(kept.size()), 3);

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kept.size()), [&](const auto& range) {
    std::vector<double> cumulative;
    for (std::size_t k = range.begin(); k != range.end(); ++k) {
      const std::size_t s = kept[k];
      const std::uint32_t first = in.offsets[s];
      const std::uint32_t n = in.strand_size(s);
      cumulative.assign(n, 0.0);
      for (std::uint32_t i = 1; i < n; ++i)
        cumulative[i] = cumulative[i - 1] + (in.positions.row(first + i).cast<double>() -
                                             in.positions.row(first + i - 1).cast<double>())
                                                .norm();
      const double length = cumulative[n - 1];
      const Eigen::Index base = static_cast<Eigen::Index>(k) * points;
      std::uint32_t seg = 0;  // current segment [seg, seg + 1] of the input strand
      for (std::uint32_t j = 0; j < points; ++j) {
        const Eigen::Index o = base + j;
        std::uint32_t a = 0;
        double u = 0.0;
        if (j == 0) {
          a = 0;
        } else if (j == points - 1) {
          a = n - 2;
          u = 1.0;
        } else {
          const double t = length * static_cast<double>(j) / static_cast<double>(points - 1);
          while (seg + 2 < n && cumulative[seg + 1] < t) ++seg;
          a = seg;
          const double span = cumulative[seg + 1] - cumulative[seg];
          u = span > 0.0 ? std::clamp((t - cumulative[seg]) / span, 0.0, 1.0) : 0.0;
        }
        const auto lerp = [&](const auto& m) -> Eigen::RowVector3f {
          if (u == 1.0) return m.row(first + a + 1);
          if (u == 0.0) return m.row(first + a);
          return ((1.0 - u) * m.row(first + a).template cast<double>() +
                  u * m.row(first + a + 1).template cast<double>())
              .template cast<float>();
        };
        out.positions.row(o) = lerp(in.positions);
        if (has_colors) out.colors.row(o) = lerp(in.colors);
        if (has_thickness)
          out.thickness[o] = static_cast<float>((1.0 - u) * in.thickness[first + a] +
                                                u * in.thickness[first + a + 1]);
      }
      if (has_normals) out.root_normals.row(static_cast<Eigen::Index>(k)) = in.root_normals.row(s);
    }
  });
  return out;
}

}  // namespace ss
