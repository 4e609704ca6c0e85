#include "core/groom/root_triangulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>

namespace ss::groom {

namespace {

using Vec2 = Eigen::Vector2d;

double orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// Positive when d lies inside the circumcircle of the counter-clockwise triangle (a, b, c).
double in_circle(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  const double ad = adx * adx + ady * ady, bd = bdx * bdx + bdy * bdy, cd = cdx * cdx + cdy * cdy;
  return adx * (bdy * cd - bd * cdy) - ady * (bdx * cd - bd * cdx) + ad * (bdx * cdy - bdy * cdx);
}

}  // namespace

Triangulation2 delaunay_triangulation(const std::vector<Vec2>& input) {
  Triangulation2 t;
  t.points = input;
  const int n = static_cast<int>(input.size());
  t.vertex_triangle.assign(input.size(), -1);
  if (n < 3) return t;
  Vec2 lo = input[0], hi = input[0];
  for (const Vec2& p : input) {
    if (!p.allFinite()) return t;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = std::max((hi - lo).maxCoeff(), 1e-300);
  const Vec2 mid = 0.5 * (lo + hi);
  const double duplicate2 = 1e-24 * extent * extent;

  // Super-triangle far outside the points; its corners are indices n, n+1, n+2.
  std::vector<Vec2> pts = input;
  const double big = 1e5 * extent;
  pts.push_back(mid + Vec2(-big, -big));
  pts.push_back(mid + Vec2(big, -big));
  pts.push_back(mid + Vec2(0, big));
  std::vector<std::array<int, 3>> tris = {{n, n + 1, n + 2}};
  std::vector<std::uint8_t> used(input.size(), 0);
  std::vector<int> inserted;

  std::vector<std::uint8_t> bad;
  std::vector<std::pair<int, int>> boundary;
  for (int i = 0; i < n; ++i) {
    const Vec2& p = pts[i];
    bool duplicate = false;
    for (int j : inserted)
      if ((pts[j] - p).squaredNorm() <= duplicate2) {
        duplicate = true;
        break;
      }
    if (duplicate) continue;
    bad.assign(tris.size(), 0);
    bool any = false;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      const auto& tr = tris[k];
      if (in_circle(pts[tr[0]], pts[tr[1]], pts[tr[2]], p) > 0) {
        bad[k] = 1;
        any = true;
      }
    }
    if (!any) continue;  // on a circle exactly or numerically lost: leave the point out
    // The cavity's boundary: edges of bad triangles not shared with another bad triangle.
    std::map<std::pair<int, int>, int> edge_count;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (!bad[k]) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = tris[k][c], b = tris[k][(c + 1) % 3];
        ++edge_count[{std::min(a, b), std::max(a, b)}];
      }
    }
    boundary.clear();
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (!bad[k]) continue;
      for (int c = 0; c < 3; ++c) {
        const int a = tris[k][c], b = tris[k][(c + 1) % 3];
        if (edge_count[{std::min(a, b), std::max(a, b)}] == 1) boundary.emplace_back(a, b);
      }
    }
    std::vector<std::array<int, 3>> next;
    next.reserve(tris.size() + 2);
    for (std::size_t k = 0; k < tris.size(); ++k)
      if (!bad[k]) next.push_back(tris[k]);
    for (const auto& [a, b] : boundary) next.push_back({a, b, i});
    tris.swap(next);
    used[i] = 1;
    inserted.push_back(i);
  }

  for (const auto& tr : tris) {
    if (tr[0] >= n || tr[1] >= n || tr[2] >= n) continue;
    if (!(orient(pts[tr[0]], pts[tr[1]], pts[tr[2]]) > 0)) continue;
    t.triangles.push_back(tr);
  }
  // Adjacency through shared edges.
  t.neighbours.assign(t.triangles.size(), {-1, -1, -1});
  std::map<std::pair<int, int>, std::pair<int, int>> edge_owner;  // directed edge -> (tri, corner)
  for (std::size_t k = 0; k < t.triangles.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const int a = t.triangles[k][(c + 1) % 3], b = t.triangles[k][(c + 2) % 3];
      edge_owner[{a, b}] = {static_cast<int>(k), c};
    }
  for (std::size_t k = 0; k < t.triangles.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const int a = t.triangles[k][(c + 1) % 3], b = t.triangles[k][(c + 2) % 3];
      const auto it = edge_owner.find({b, a});
      if (it != edge_owner.end()) t.neighbours[k][c] = it->second.first;
    }
  for (std::size_t k = 0; k < t.triangles.size(); ++k)
    for (int c = 0; c < 3; ++c)
      if (t.vertex_triangle[t.triangles[k][c]] < 0)
        t.vertex_triangle[t.triangles[k][c]] = static_cast<int>(k);
  return t;
}

int locate_triangle(const Triangulation2& t, const Vec2& q, int start, Eigen::Vector3d* weights) {
  if (t.triangles.empty() || !q.allFinite()) return -1;
  int cur = start >= 0 && start < static_cast<int>(t.triangles.size()) ? start : 0;
  const int limit = 3 * static_cast<int>(t.triangles.size()) + 3;
  for (int step = 0; step < limit; ++step) {
    const auto& tr = t.triangles[cur];
    const Vec2 &a = t.points[tr[0]], &b = t.points[tr[1]], &c = t.points[tr[2]];
    // Edge opposite corner k runs from corner k+1 to corner k+2.
    const double w0 = orient(b, c, q), w1 = orient(c, a, q), w2 = orient(a, b, q);
    int exit_corner = -1;
    double worst = 0;
    const double w[3] = {w0, w1, w2};
    for (int k = 0; k < 3; ++k)
      if (w[k] < worst) {
        worst = w[k];
        exit_corner = k;
      }
    if (exit_corner < 0) {
      const double sum = w0 + w1 + w2;
      if (!(sum > 0)) return -1;
      if (weights) *weights = Eigen::Vector3d(w0, w1, w2) / sum;
      return cur;
    }
    const int next = t.neighbours[cur][exit_corner];
    if (next < 0) return -1;
    cur = next;
  }
  return -1;
}

}  // namespace ss::groom
