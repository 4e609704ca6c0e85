#pragma once
// StrandSet payload: strands of variable point count stored as structure of arrays.
// Strand s owns points [offsets[s], offsets[s+1]); point 0 of a strand is its root. Metres.
#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace ss {

using PointMatrix = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct StrandSetData {
  PointMatrix positions;               // P x 3, all points of all strands
  std::vector<std::uint32_t> offsets;  // S + 1 entries, offsets[0] = 0, offsets[S] = P
  PointMatrix root_normals;            // S x 3 scalp normal at each root, or empty
  PointMatrix colors;                  // empty, or P x 3 linear RGB in [0, 1]
  Eigen::VectorXf thickness;           // empty, or P radii in metres

  std::size_t strand_count() const { return offsets.empty() ? 0 : offsets.size() - 1; }
  std::size_t point_count() const { return static_cast<std::size_t>(positions.rows()); }
  std::uint32_t strand_size(std::size_t s) const { return offsets[s + 1] - offsets[s]; }
  Eigen::Vector3f root(std::size_t s) const { return positions.row(offsets[s]).transpose(); }
  std::size_t segment_count() const { return point_count() - strand_count(); }

  // Empty string when offsets, positions and optional arrays agree in size and are finite;
  // otherwise a description of the first problem found.
  std::string validate() const;
  // Builds a set from polylines, one strand per polyline, points in order (root first).
  static StrandSetData from_polylines(const std::vector<std::vector<Eigen::Vector3f>>& strands);
  // Builds a set of `strands` strands with `points_per_strand` points each (positions zeroed).
  static StrandSetData uniform(std::size_t strands, std::uint32_t points_per_strand);
};

}  // namespace ss
