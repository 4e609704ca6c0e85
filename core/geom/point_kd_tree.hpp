#pragma once
// A nanoflann k-d tree over a vector of points (metres), read in place: the adaptor owns nothing,
// so the vector must outlive the tree and stay unchanged while it is queried.
#include <Eigen/Core>
#include <nanoflann.hpp>

#include <cstdint>
#include <vector>

namespace ss::geom {

struct PointVectorAdaptor {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][int(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using PointKdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointVectorAdaptor>,
                                        PointVectorAdaptor, 3, std::uint32_t>;

}  // namespace ss::geom
