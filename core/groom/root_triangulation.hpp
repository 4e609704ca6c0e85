#pragma once
// Delaunay triangulation of guide roots in a plane parametrisation of the scalp, for barycentric
// interpolation weights.
#include <Eigen/Core>

#include <array>
#include <vector>

namespace ss::groom {

struct Triangulation2 {
  std::vector<Eigen::Vector2d> points;
  std::vector<std::array<int, 3>> triangles;   // counter-clockwise point indices
  std::vector<std::array<int, 3>> neighbours;  // triangle across the edge opposite corner c, -1 on
                                               // the hull
  std::vector<int> vertex_triangle;            // a triangle using each point, -1 when none
                                               // (duplicate points)
};

// Delaunay triangulation (Bowyer-Watson, O(n^2) worst case: meant for up to a few thousand
// guides) of `points`. Points closer than 1e-12 of the extent to an earlier one are left out.
// Fewer than three distinct, non-collinear points give no triangles. Deterministic.
Triangulation2 delaunay_triangulation(const std::vector<Eigen::Vector2d>& points);

// Index of the triangle containing q, found by walking from triangle `start` (any valid index),
// with q's barycentric weights for the triangle's corners in *weights; -1 when q lies outside the
// triangulation (or it has no triangles).
int locate_triangle(const Triangulation2& t, const Eigen::Vector2d& q, int start,
                    Eigen::Vector3d* weights);

}  // namespace ss::groom
