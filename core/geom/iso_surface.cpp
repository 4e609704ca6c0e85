#include "core/geom/iso_surface.hpp"

#include "core/memory/huge_pages.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <vector>

namespace ss::geom {

namespace {

using Vec3 = Eigen::Vector3f;

// Marching cubes with a table built from one rule applied per cube face: on a face, each inside
// corner run is cut off by a segment between its two crossing edges (so an ambiguous face keeps
// its inside corners apart). Neighbouring cubes see the same segments on their shared face, so
// the patches close up; each cube's segments chain into loops, and every loop becomes a fan whose
// diagonals join edges that share no cube face, i.e. run strictly inside the cube. The result is
// a closed, oriented 2-manifold whenever no node value is exactly zero.
struct CubeCase {
  std::vector<std::array<std::int8_t, 3>> triangles;  // cube edge ids
};

struct CubeTable {
  std::array<std::array<int, 2>, 12> edge_corners{};
  std::array<CubeCase, 256> cases;
};

const CubeTable& cube_table() {
  static const CubeTable table = [] {
    CubeTable t;
    int edge_of[8][8];
    int edge_faces[12] = {};
    int n = 0;
    for (int d = 0; d < 3; ++d)
      for (int a = 0; a < 8; ++a)
        if (!(a & (1 << d))) {
          const int b = a | (1 << d);
          t.edge_corners[n] = {a, b};
          edge_of[a][b] = edge_of[b][a] = n;
          ++n;
        }
    // Faces: corners listed counter-clockwise seen from outside the cube.
    std::array<std::array<int, 4>, 6> faces;
    for (int d = 0; d < 3; ++d)
      for (int side = 0; side < 2; ++side) {
        const int u = 1 << ((d + 1) % 3), v = 1 << ((d + 2) % 3), w = side ? 1 << d : 0;
        std::array<int, 4> q = {w, w | u, w | u | v, w | v};  // CCW around +d
        if (!side) std::swap(q[1], q[3]);
        faces[2 * d + side] = q;
        for (int i = 0; i < 4; ++i)
          edge_faces[edge_of[q[i]][q[(i + 1) % 4]]] |= 1 << (2 * d + side);
      }
    const auto shares_face = [&](int e0, int e1) { return (edge_faces[e0] & edge_faces[e1]) != 0; };
    const auto corner = [](int c) { return Vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); };
    const auto midpoint = [&](int e) -> Vec3 {
      return 0.5f * (corner(t.edge_corners[e][0]) + corner(t.edge_corners[e][1]));
    };

    std::array<std::vector<std::vector<int>>, 256> loops;
    for (int mask = 1; mask < 255; ++mask) {
      int next[12];
      std::fill(next, next + 12, -1);
      for (const auto& q : faces) {
        const auto inside = [&](int i) { return (mask >> q[(i + 4) % 4]) & 1; };
        for (int i = 0; i < 4; ++i) {
          if (!inside(i) || inside(i + 1)) continue;  // e_i is where the CCW walk leaves the inside
          int k = i;
          while (inside(k)) k = (k + 3) % 4;  // back over the inside run to its entry crossing
          next[edge_of[q[i]][q[(i + 1) % 4]]] = edge_of[q[k]][q[(k + 1) % 4]];
        }
      }
      bool seen[12] = {};
      for (int e = 0; e < 12; ++e) {
        if (next[e] < 0 || seen[e]) continue;
        std::vector<int> loop;
        for (int c = e; !seen[c]; c = next[c]) {
          seen[c] = true;
          loop.push_back(c);
        }
        loops[mask].push_back(loop);
      }
    }
    // Orientation: with corner 0 alone inside, the triangle must face away from it.
    bool reverse;
    {
      const auto& l = loops[1][0];
      const Vec3 nrm = (midpoint(l[1]) - midpoint(l[0])).cross(midpoint(l[2]) - midpoint(l[0]));
      reverse = nrm.dot(Vec3(1, 1, 1)) < 0;
    }
    for (int mask = 1; mask < 255; ++mask) {
      CubeCase& cc = t.cases[mask];
      for (auto loop : loops[mask]) {
        if (reverse) std::reverse(loop.begin(), loop.end());
        const int m = static_cast<int>(loop.size());
        int start = -1;
        for (int k = 0; k < m && start < 0; ++k) {
          bool ok = true;
          for (int j = 2; j <= m - 2 && ok; ++j) ok = !shares_face(loop[k], loop[(k + j) % m]);
          if (ok) start = k;
        }
        // Every loop of the face rule has a fan start; a loop without one would need an extra
        // vertex, so refuse to build a table that could break the manifold guarantee.
        if (start < 0) throw std::logic_error("marching cubes table: loop without an interior fan");
        for (int j = 1; j + 1 < m; ++j)
          cc.triangles.push_back({static_cast<std::int8_t>(loop[start]),
                                  static_cast<std::int8_t>(loop[(start + j) % m]),
                                  static_cast<std::int8_t>(loop[(start + j + 1) % m])});
      }
    }
    return t;
  }();
  return table;
}

constexpr int kBlock = 4;

// The grid seen as blocks of kBlock^3 nodes, with the strides the passes share. Only the active
// blocks (set by mark_active_blocks) are visited.
struct BlockGrid {
  const ScalarGrid& g;
  const float* f;
  std::size_t stride[3];
  std::size_t offsets[8];  // from a cell's lowest corner to corner c
  int bx, by, bz;
  std::vector<std::uint8_t> active;

  explicit BlockGrid(const ScalarGrid& grid)
      : g(grid),
        f(grid.values.get()),
        stride{1, static_cast<std::size_t>(grid.nx), static_cast<std::size_t>(grid.nx) * grid.ny},
        bx((grid.nx + kBlock - 1) / kBlock),
        by((grid.ny + kBlock - 1) / kBlock),
        bz((grid.nz + kBlock - 1) / kBlock) {
    for (int c = 0; c < 8; ++c)
      offsets[c] = (c & 1) * stride[0] + ((c >> 1) & 1) * stride[1] + ((c >> 2) & 1) * stride[2];
  }
  std::size_t block(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(bx) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(by) * k);
  }
  // Whether the edge from node n along d joins nodes of different signs.
  bool crossing(std::size_t n, int d, bool inside_node) const {
    return (f[n + stride[d]] < 0) != inside_node;
  }
  // Whether node (i, j, k) has an edge along d inside the grid.
  bool edge_ok(int i, int j, int k, int d) const {
    return d == 0 ? i + 1 < g.nx : d == 1 ? j + 1 < g.ny : k + 1 < g.nz;
  }
  // Visits the nodes (and so the cells whose lowest corner they are) of the active blocks of
  // one block layer, in a fixed order.
  template <typename Visit>
  void for_layer_nodes(int bk, Visit&& visit) const {
    constexpr int B = kBlock;
    const int k_end = std::min((bk + 1) * B, g.nz);
    for (int bj = 0; bj < by; ++bj)
      for (int bi = 0; bi < bx; ++bi) {
        if (!active[block(bi, bj, bk)]) continue;
        const int j_end = std::min((bj + 1) * B, g.ny), i_end = std::min((bi + 1) * B, g.nx);
        for (int k = bk * B; k < k_end; ++k)
          for (int j = bj * B; j < j_end; ++j)
            for (int i = bi * B; i < i_end; ++i) visit(i, j, k);
      }
  }
};

// Signs present in each block of B^3 nodes (bit 0: a negative node, bit 1: a positive one).
// A block is active when it and its +x/+y/+z neighbours hold both signs: otherwise every node
// its edges and cells touch has the same sign and nothing crosses, so skipping it cannot
// change the surface.
void mark_active_blocks(BlockGrid* bg) {
  const ScalarGrid& g = bg->g;
  constexpr int B = kBlock;
  const int bx = bg->bx, by = bg->by, bz = bg->bz;
  std::vector<std::uint8_t> signs(static_cast<std::size_t>(bx) * by * bz, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, bz), [&](const tbb::blocked_range<int>& r) {
    for (int bk = r.begin(); bk < r.end(); ++bk)
      for (int bj = 0; bj < by; ++bj)
        for (int bi = 0; bi < bx; ++bi) {
          std::uint8_t s = 0;
          const int k_end = std::min((bk + 1) * B, g.nz), j_end = std::min((bj + 1) * B, g.ny),
                    i_end = std::min((bi + 1) * B, g.nx);
          for (int k = bk * B; k < k_end && s != 3; ++k)
            for (int j = bj * B; j < j_end; ++j) {
              const float* row = g.values.get() + g.index(0, j, k);
              for (int i = bi * B; i < i_end; ++i) s |= row[i] < 0 ? 1 : 2;
            }
          signs[bg->block(bi, bj, bk)] = s;
        }
  });
  bg->active.assign(signs.size(), 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, bz), [&](const tbb::blocked_range<int>& r) {
    for (int bk = r.begin(); bk < r.end(); ++bk)
      for (int bj = 0; bj < by; ++bj)
        for (int bi = 0; bi < bx; ++bi) {
          std::uint8_t s = 0;
          for (int c = 0; c < 8; ++c) {
            const int i = std::min(bi + (c & 1), bx - 1), j = std::min(bj + ((c >> 1) & 1), by - 1),
                      k = std::min(bk + ((c >> 2) & 1), bz - 1);
            s |= signs[bg->block(i, j, k)];
          }
          bg->active[bg->block(bi, bj, bk)] = s == 3;
        }
  });
}

// Pass 1: the first vertex id of each block layer (bz + 1 entries, the last the total), from
// the crossing edges per layer, so vertex ids follow a fixed order on any thread count.
std::vector<int> first_vertex_per_layer(const BlockGrid& bg) {
  const ScalarGrid& g = bg.g;
  const float* f = bg.f;
  std::vector<int> layer_count(bg.bz + 1, 0);
  tbb::parallel_for(tbb::blocked_range<int>(0, bg.bz), [&](const tbb::blocked_range<int>& r) {
    for (int bk = r.begin(); bk < r.end(); ++bk) {
      int count = 0;
      bg.for_layer_nodes(bk, [&](int i, int j, int k) {
        const std::size_t n = g.index(i, j, k);
        const bool in = f[n] < 0;
        for (int d = 0; d < 3; ++d) count += bg.edge_ok(i, j, k, d) && bg.crossing(n, d, in);
      });
      layer_count[bk + 1] = count;
    }
  });
  for (int bk = 0; bk < bg.bz; ++bk) layer_count[bk + 1] += layer_count[bk];
  return layer_count;
}

// Pass 2: a vertex on every crossing edge, at the linear zero (kept off the nodes), into
// out->points; vertex_of_edge[3 n + d] its id for the edge from node n along d.
void place_vertices(const BlockGrid& bg, const std::vector<int>& layer_first, int* vertex_of_edge,
                    IsoSurface* out) {
  const ScalarGrid& g = bg.g;
  const float* f = bg.f;
  out->points.resize(layer_first[bg.bz]);
  tbb::parallel_for(tbb::blocked_range<int>(0, bg.bz), [&](const tbb::blocked_range<int>& r) {
    for (int bk = r.begin(); bk < r.end(); ++bk) {
      int id = layer_first[bk];
      bg.for_layer_nodes(bk, [&](int i, int j, int k) {
        const std::size_t n = g.index(i, j, k);
        const bool in = f[n] < 0;
        for (int d = 0; d < 3; ++d) {
          if (!bg.edge_ok(i, j, k, d) || !bg.crossing(n, d, in)) continue;
          const float fa = f[n], fb = f[n + bg.stride[d]];
          const float t = std::clamp(fa / (fa - fb), 1e-3f, 1.0f - 1e-3f);
          Vec3 p = g.position(i, j, k);
          p[d] += t * g.spacing;
          out->points[id] = p;
          vertex_of_edge[3 * n + d] = id++;
        }
      });
    }
  });
}

// Pass 3: each cell's triangles from the table, per block layer, concatenated in layer order
// into out->triangles.
void build_triangles(const BlockGrid& bg, const int* vertex_of_edge, IsoSurface* out) {
  const ScalarGrid& g = bg.g;
  const float* f = bg.f;
  const CubeTable& table = cube_table();
  std::vector<std::vector<std::array<int, 3>>> layer_tris(bg.bz);
  tbb::parallel_for(tbb::blocked_range<int>(0, bg.bz), [&](const tbb::blocked_range<int>& r) {
    for (int bk = r.begin(); bk < r.end(); ++bk) {
      auto& tris = layer_tris[bk];
      bg.for_layer_nodes(bk, [&](int i, int j, int k) {
        if (i + 1 >= g.nx || j + 1 >= g.ny || k + 1 >= g.nz) return;
        const std::size_t base = g.index(i, j, k);
        int mask = 0;
        for (int c = 0; c < 8; ++c)
          if (f[base + bg.offsets[c]] < 0) mask |= 1 << c;
        if (mask == 0 || mask == 255) return;
        for (const auto& tri : table.cases[mask].triangles) {
          std::array<int, 3> v;
          for (int a = 0; a < 3; ++a) {
            const int ca = table.edge_corners[tri[a]][0], cb = table.edge_corners[tri[a]][1];
            const int d = (ca ^ cb) == 1 ? 0 : (ca ^ cb) == 2 ? 1 : 2;
            v[a] = vertex_of_edge[3 * (base + bg.offsets[ca]) + d];
          }
          tris.push_back(v);
        }
      });
    }
  });
  std::size_t total = 0;
  for (const auto& t : layer_tris) total += t.size();
  out->triangles.reserve(total);
  for (const auto& t : layer_tris) out->triangles.insert(out->triangles.end(), t.begin(), t.end());
}

}  // namespace

IsoSurface extract_iso_surface(const ScalarGrid& g) {
  if (g.empty()) throw std::invalid_argument("extract_iso_surface: empty grid");
  BlockGrid bg(g);
  mark_active_blocks(&bg);
  const std::vector<int> layer_first = first_vertex_per_layer(bg);
  // Only entries of crossing edges are ever written or read, so the id array is left
  // uninitialised.
  const std::size_t nodes = g.node_count();
  std::unique_ptr<int[]> vertex_of_edge(new int[3 * nodes]);
  advise_huge_pages(vertex_of_edge.get(), sizeof(int) * 3 * nodes);
  IsoSurface out;
  place_vertices(bg, layer_first, vertex_of_edge.get(), &out);
  build_triangles(bg, vertex_of_edge.get(), &out);
  return out;
}

}  // namespace ss::geom
