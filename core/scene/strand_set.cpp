#include "core/scene/strand_set.hpp"

#include <string>

namespace ss {

std::string StrandSetData::validate() const {
  if (offsets.empty()) return positions.rows() == 0 ? "" : "points without strand offsets";
  if (offsets.front() != 0) return "first strand offset is not 0";
  for (std::size_t s = 0; s + 1 < offsets.size(); ++s)
    if (offsets[s + 1] < offsets[s])
      return "strand offsets decrease at strand " + std::to_string(s);
  if (offsets.back() != positions.rows())
    return "last strand offset " + std::to_string(offsets.back()) + " != point count " +
           std::to_string(positions.rows());
  if (root_normals.rows() != 0 && static_cast<std::size_t>(root_normals.rows()) != strand_count())
    return "root normal count differs from strand count";
  if (colors.rows() != 0 && colors.rows() != positions.rows())
    return "colour count differs from point count";
  if (thickness.size() != 0 && thickness.size() != positions.rows())
    return "thickness count differs from point count";
  if (!positions.allFinite()) return "non-finite point position";
  return "";
}

StrandSetData StrandSetData::from_polylines(
    const std::vector<std::vector<Eigen::Vector3f>>& strands) {
  StrandSetData set;
  std::size_t total = 0;
  for (const auto& s : strands) total += s.size();
  set.positions.resize(static_cast<Eigen::Index>(total), 3);
  set.offsets.reserve(strands.size() + 1);
  set.offsets.push_back(0);
  Eigen::Index row = 0;
  for (const auto& s : strands) {
    for (const auto& p : s) set.positions.row(row++) = p.transpose();
    set.offsets.push_back(static_cast<std::uint32_t>(row));
  }
  return set;
}

StrandSetData StrandSetData::uniform(std::size_t strands, std::uint32_t points_per_strand) {
  StrandSetData data;
  data.positions = PointMatrix::Zero(static_cast<Eigen::Index>(strands * points_per_strand), 3);
  data.offsets.resize(strands + 1);
  for (std::size_t s = 0; s <= strands; ++s)
    data.offsets[s] = static_cast<std::uint32_t>(s * points_per_strand);
  return data;
}

}  // namespace ss
