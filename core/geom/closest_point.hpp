#pragma once
// Closest points on triangles.
#include <Eigen/Core>

namespace ss::geom {

// The point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision Detection 5.1.5), as
// the barycentric weights of a, b and c; a degenerate triangle gives its first corner.
Eigen::Vector3f closest_point_barycentric(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                          const Eigen::Vector3f& b, const Eigen::Vector3f& c);

}  // namespace ss::geom
