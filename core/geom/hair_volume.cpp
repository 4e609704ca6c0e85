#include "core/geom/hair_volume.hpp"

#include "core/geom/distance_transform.hpp"
#include "core/geom/iso_surface.hpp"
#include "core/geom/surface_query.hpp"
#include "core/scene/mesh.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::geom {

namespace {

using Vec3 = Eigen::Vector3f;
using Mask = std::vector<std::uint8_t>;

constexpr float kFar = 1.0f;  // stands in for "no solid anywhere", metres

struct Lattice {
  Vec3 origin;
  float h = 0;
  int n[3] = {0, 0, 0};
  std::size_t nodes() const { return static_cast<std::size_t>(n[0]) * n[1] * n[2]; }
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(n[1]) * k);
  }
  Vec3 position(int i, int j, int k) const {
    return origin + h * Vec3(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
  }
};

// Nodes inside the closed head: crossing parity along grid lines in x, y and z, by majority.
// Lines that miss the head's box are outside throughout and cost nothing.
Mask inside_head(const SurfaceQuery& head, const Lattice& g, const Vec3& lo, const Vec3& hi) {
  std::vector<std::uint8_t> votes(g.nodes(), 0);
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const std::size_t lines = static_cast<std::size_t>(g.n[a]) * g.n[b];
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, lines, 16), [&](const auto& r) {
      for (std::size_t line = r.begin(); line < r.end(); ++line) {
        int ijk[3];
        ijk[a] = static_cast<int>(line % static_cast<std::size_t>(g.n[a]));
        ijk[b] = static_cast<int>(line / static_cast<std::size_t>(g.n[a]));
        ijk[axis] = 0;
        const Vec3 start = g.position(ijk[0], ijk[1], ijk[2]);
        if (start[a] < lo[a] || start[a] > hi[a] || start[b] < lo[b] || start[b] > hi[b]) continue;
        Vec3 dir = Vec3::Zero();
        dir[axis] = 1.0f;
        const Vec3 origin = start - g.h * dir;  // one cell before the first node
        const auto hits = head.crossings(origin, dir, g.h * static_cast<float>(g.n[axis] + 1), 0);
        std::size_t next = 0;
        int parity = 0;
        for (int q = 0; q < g.n[axis]; ++q) {
          const float t = g.h * static_cast<float>(q + 1);
          while (next < hits.size() && hits[next].distance < t) {
            parity ^= 1;
            ++next;
          }
          ijk[axis] = q;
          votes[g.index(ijk[0], ijk[1], ijk[2])] += static_cast<std::uint8_t>(parity);
        }
      }
    });
  }
  Mask inside(g.nodes());
  for (std::size_t i = 0; i < inside.size(); ++i) inside[i] = votes[i] >= 2;
  return inside;
}

// Nodes of the cells the strands pass through: segments sampled every half cell, all eight
// corners of each sample's cell marked, so trilinear interpolation inside such a cell sees only
// solid corners. Strands are marked in parallel; every write stores the same value.
Mask strand_cells(const StrandSetData& strands, const Lattice& g) {
  Mask mask(g.nodes(), 0);
  const float inv = 1.0f / g.h;
  const auto mark = [&](const Vec3& p) {
    const Vec3 u = (p - g.origin) * inv;
    int c[3];
    for (int d = 0; d < 3; ++d)
      c[d] = std::clamp(static_cast<int>(std::floor(u[d])), 0, g.n[d] - 2);
    for (int corner = 0; corner < 8; ++corner)
      std::atomic_ref<std::uint8_t>(mask[g.index(c[0] + (corner & 1), c[1] + ((corner >> 1) & 1),
                                                 c[2] + ((corner >> 2) & 1))])
          .store(1, std::memory_order_relaxed);
  };
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, strands.strand_count(), 64), [&](const auto& r) {
        for (std::size_t s = r.begin(); s < r.end(); ++s) {
          const std::uint32_t begin = strands.offsets[s], end = strands.offsets[s + 1];
          if (begin == end) continue;
          mark(strands.positions.row(begin).transpose());
          for (std::uint32_t i = begin + 1; i < end; ++i) {
            const Vec3 a = strands.positions.row(i - 1).transpose();
            const Vec3 b = strands.positions.row(i).transpose();
            const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() * 2.0f * inv)));
            for (int k = 1; k <= steps; ++k)
              mark(a + (b - a) * (static_cast<float>(k) / static_cast<float>(steps)));
          }
        }
      });
  return mask;
}

// Morphological closing of `set` by a ball of `radius` cells: dilation then erosion, both exact
// through Euclidean distance transforms.
Mask closing(const Mask& set, const Lattice& g, float radius) {
  const float r2 = radius * radius;
  const std::vector<float> d1 = squared_distance_transform(set, g.n[0], g.n[1], g.n[2]);
  Mask outside_dilated(g.nodes());
  for (std::size_t i = 0; i < d1.size(); ++i) outside_dilated[i] = !(d1[i] <= r2);
  const std::vector<float> d2 = squared_distance_transform(outside_dilated, g.n[0], g.n[1], g.n[2]);
  Mask closed(g.nodes());
  for (std::size_t i = 0; i < d2.size(); ++i) closed[i] = set[i] || d2[i] > r2;
  return closed;
}

// Makes the inside of `outer` one solid piece: inside nodes (negative) that are not 6-connected
// to the largest inside component are moved outside, and outside pockets not 18-connected to the
// grid boundary are filled. The extraction's cube table joins inside nodes across cube edges
// only and outside nodes across edges and face diagonals (never a cube's body diagonal), so the
// surface becomes one closed sheet. The hair field follows: removed islands leave the
// hair volume, filled pockets join it.
void keep_one_piece(const Lattice& g, float* outer, float* field) {
  const std::size_t N = g.nodes();
  const int sx = 1, sy = g.n[0], sz = g.n[0] * g.n[1];
  std::vector<std::int32_t> comp(N, -1);
  std::vector<std::size_t> queue;
  std::vector<std::size_t> sizes;
  for (std::size_t start = 0; start < N; ++start) {
    if (!(outer[start] < 0) || comp[start] >= 0) continue;
    const auto c = static_cast<std::int32_t>(sizes.size());
    std::size_t count = 0;
    queue.assign(1, start);
    comp[start] = c;
    while (!queue.empty()) {
      const std::size_t n = queue.back();
      queue.pop_back();
      ++count;
      const int i = static_cast<int>(n % sy), j = static_cast<int>((n / sy) % g.n[1]),
                k = static_cast<int>(n / sz);
      const auto visit = [&](bool ok, std::size_t m) {
        if (ok && outer[m] < 0 && comp[m] < 0) {
          comp[m] = c;
          queue.push_back(m);
        }
      };
      visit(i > 0, n - sx);
      visit(i + 1 < g.n[0], n + sx);
      visit(j > 0, n - sy);
      visit(j + 1 < g.n[1], n + sy);
      visit(k > 0, n - sz);
      visit(k + 1 < g.n[2], n + sz);
    }
    sizes.push_back(count);
  }
  if (sizes.empty()) return;
  const auto keep =
      static_cast<std::int32_t>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  const float step = 0.5f * g.h;
  for (std::size_t n = 0; n < N; ++n)
    if (comp[n] >= 0 && comp[n] != keep) {
      outer[n] = step;
      field[n] = std::max(field[n], step);
    }
  // Outside nodes reachable from the boundary (18-connected flood fill).
  std::vector<std::uint8_t> reached(N, 0);
  queue.clear();
  for (int k = 0; k < g.n[2]; ++k)
    for (int j = 0; j < g.n[1]; ++j)
      for (int i = 0; i < g.n[0]; ++i) {
        const bool boundary =
            i == 0 || j == 0 || k == 0 || i + 1 == g.n[0] || j + 1 == g.n[1] || k + 1 == g.n[2];
        const std::size_t n = g.index(i, j, k);
        if (boundary && !(outer[n] < 0) && !reached[n]) {
          reached[n] = 1;
          queue.push_back(n);
        }
      }
  while (!queue.empty()) {
    const std::size_t n = queue.back();
    queue.pop_back();
    const int i = static_cast<int>(n % sy), j = static_cast<int>((n / sy) % g.n[1]),
              k = static_cast<int>(n / sz);
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (di != 0 && dj != 0 && dk != 0) continue;  // corners do not connect outside
          const int a = i + di, b = j + dj, c = k + dk;
          if (a < 0 || b < 0 || c < 0 || a >= g.n[0] || b >= g.n[1] || c >= g.n[2]) continue;
          const std::size_t m = g.index(a, b, c);
          if (!(outer[m] < 0) && !reached[m]) {
            reached[m] = 1;
            queue.push_back(m);
          }
        }
  }
  for (std::size_t n = 0; n < N; ++n)
    if (!(outer[n] < 0) && !reached[n]) {
      outer[n] = -step;
      field[n] = std::min(field[n], -step);
    }
}

void check_options(const HairVolumeOptions& o) {
  const auto ok = [](float v) { return std::isfinite(v) && v > 0; };
  if (!ok(o.cell) || o.cell < 1e-4f)
    throw std::invalid_argument("HairVolumeOptions: cell must be at least 0.1 mm");
  if (!ok(o.closing_radius) && o.closing_radius != 0)
    throw std::invalid_argument("HairVolumeOptions: closing_radius must be finite and >= 0");
  if (!ok(o.margin)) throw std::invalid_argument("HairVolumeOptions: margin must be positive");
  if (o.max_nodes < 8) throw std::invalid_argument("HairVolumeOptions: max_nodes too small");
}

// The head's bounding box; refuses a non-finite vertex.
void head_box(const MeshData& head, Vec3* lo, Vec3* hi) {
  *lo = Vec3::Constant(std::numeric_limits<float>::max());
  *hi = -*lo;
  for (const auto vh : head.mesh.vertices()) {
    const auto& q = head.mesh.point(vh);
    const Vec3 p(q[0], q[1], q[2]);
    if (!p.allFinite())
      throw std::invalid_argument("build_hair_volume: head vertex " + std::to_string(vh.idx()) +
                                  " is not finite");
    *lo = lo->cwiseMin(p);
    *hi = hi->cwiseMax(p);
  }
}

// The lattice over head and strands, padded by the closing radius, the margin and three cells
// (so that every boundary node lies outside both parts); refuses one above options.max_nodes.
Lattice volume_lattice(const Vec3& head_lo, const Vec3& head_hi, const StrandSetData& strands,
                       const HairVolumeOptions& options) {
  const Vec3 strand_lo = strands.positions.colwise().minCoeff().transpose();
  const Vec3 strand_hi = strands.positions.colwise().maxCoeff().transpose();
  Lattice g;
  g.h = options.cell;
  const float pad = options.closing_radius + options.margin + 3.0f * g.h;
  const Vec3 lo = head_lo.cwiseMin(strand_lo) - Vec3::Constant(pad);
  const Vec3 hi = head_hi.cwiseMax(strand_hi) + Vec3::Constant(pad);
  g.origin = lo;
  double nodes = 1;
  for (int d = 0; d < 3; ++d) {
    const double n = std::ceil(static_cast<double>(hi[d] - lo[d]) / g.h) + 1;
    nodes *= n;
    if (nodes > static_cast<double>(options.max_nodes))
      throw std::invalid_argument("build_hair_volume: a " + std::to_string(g.h * 1e3) +
                                  " mm grid over the head and strands needs more than " +
                                  std::to_string(options.max_nodes) + " nodes");
    g.n[d] = static_cast<int>(n);
  }
  return g;
}

// Solid hair: the closing of strands and head, less what closing the bare head alone fills.
Mask hair_solid(const Mask& strand, const Mask& head_in, const Lattice& g, float radius) {
  const std::size_t N = g.nodes();
  Mask with_head(N);
  for (std::size_t i = 0; i < N; ++i) with_head[i] = strand[i] || head_in[i];
  const Mask closed_all = closing(with_head, g, radius);
  const Mask closed_head = closing(head_in, g, radius);
  Mask solid(N);
  for (std::size_t i = 0; i < N; ++i)
    solid[i] = (closed_all[i] && !closed_head[i]) || (strand[i] && !head_in[i]);
  return solid;
}

// Per node, the hair's signed distance (the solid offset by the margin: distance to the
// nearest solid node, less the margin) into hair_d and the head's into head_d: a voxel
// estimate, made exact within two cells of the head where the surface or the containment of
// fibres reads it (the estimate is within a cell of the truth).
void hair_and_head_distances(const Mask& solid, const Mask& head_in, const Lattice& g,
                             const SurfaceQuery& head_query, const HairVolumeOptions& options,
                             float* hair_d, float* head_d) {
  const std::size_t N = g.nodes();
  const std::vector<float> to_solid = squared_distance_transform(solid, g.n[0], g.n[1], g.n[2]);
  const std::vector<float> to_head_in = squared_distance_transform(head_in, g.n[0], g.n[1], g.n[2]);
  Mask head_out(N);
  for (std::size_t i = 0; i < N; ++i) head_out[i] = !head_in[i];
  const std::vector<float> to_head_out =
      squared_distance_transform(head_out, g.n[0], g.n[1], g.n[2]);
  const float band = 2.0f * g.h;
  tbb::parallel_for(tbb::blocked_range<int>(0, g.n[2]), [&](const tbb::blocked_range<int>& r) {
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j < g.n[1]; ++j)
        for (int i = 0; i < g.n[0]; ++i) {
          const std::size_t n = g.index(i, j, k);
          const float s = std::isfinite(to_solid[n]) ? std::sqrt(to_solid[n]) * g.h : kFar;
          hair_d[n] = s - options.margin;
          float d = head_in[n] ? -(std::sqrt(to_head_out[n]) - 0.5f) * g.h
                               : (std::sqrt(to_head_in[n]) - 0.5f) * g.h;
          if (std::abs(d) < band) {
            const SurfaceHit hit = head_query.closest_point(g.position(i, j, k), band + g.h);
            if (hit.valid()) d = head_in[n] ? -hit.distance : hit.distance;
          }
          head_d[n] = d;
        }
  });
}

// The largest field value at the corners of each cell (indexed by its lowest node), +inf for
// the nodes on the far faces, so that a cell wholly outside is skipped in one read.
void field_cell_maxima(const Lattice& g, HairVolume* volume) {
  volume->field_cell_max.assign(g.nodes(), std::numeric_limits<float>::infinity());
  tbb::parallel_for(tbb::blocked_range<int>(0, g.n[2] - 1), [&](const tbb::blocked_range<int>& r) {
    const float* f = volume->field.values.get();
    const std::size_t sy = static_cast<std::size_t>(g.n[0]), sz = sy * g.n[1];
    for (int k = r.begin(); k < r.end(); ++k)
      for (int j = 0; j + 1 < g.n[1]; ++j)
        for (int i = 0; i + 1 < g.n[0]; ++i) {
          const std::size_t n = g.index(i, j, k);
          volume->field_cell_max[n] = std::max({f[n], f[n + 1], f[n + sy], f[n + sy + 1], f[n + sz],
                                                f[n + sz + 1], f[n + sz + sy], f[n + sz + sy + 1]});
        }
  });
}

// The marching-cubes surface as a mesh; a non-manifold triangle is a bug, so it throws.
std::shared_ptr<MeshData> surface_mesh(const IsoSurface& iso) {
  auto surface = std::make_shared<MeshData>();
  TriMesh& mesh = surface->mesh;
  mesh.reserve(iso.points.size(), iso.points.size() + iso.triangles.size() + 16,
               iso.triangles.size());
  std::vector<TriMesh::VertexHandle> handles(iso.points.size());
  for (std::size_t v = 0; v < iso.points.size(); ++v)
    handles[v] =
        mesh.add_vertex(TriMesh::Point(iso.points[v].x(), iso.points[v].y(), iso.points[v].z()));
  const QuietOpenMesh quiet;  // a rejected face is reported below
  for (const auto& t : iso.triangles)
    if (!mesh.add_face(handles[t[0]], handles[t[1]], handles[t[2]]).is_valid())
      throw std::runtime_error("build_hair_volume: marching produced a non-manifold triangle");
  return surface;
}

// Labels of the surface's vertices: Hair where the hair solid forms the surface, else the
// head's label there (the nearest corner of the nearest head face).
void label_surface(const IsoSurface& iso, const Lattice& g, const std::vector<float>& hair_d,
                   const MeshData& head, const SurfaceQuery& head_query, const HairVolume& volume,
                   MeshData* surface) {
  ScalarGrid hair_grid;
  hair_grid.allocate(g.origin, g.h, g.n[0], g.n[1], g.n[2]);
  std::copy(hair_d.begin(), hair_d.end(), hair_grid.values.get());
  surface->labels.assign(iso.points.size(), static_cast<std::uint8_t>(RegionLabel::Unlabelled));
  const bool head_labels = head.has_labels();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, iso.points.size(), 256), [&](const auto& r) {
    for (std::size_t v = r.begin(); v < r.end(); ++v) {
      const Vec3& p = iso.points[v];
      if (hair_grid.sample(p) < volume.head_distance.sample(p)) {
        surface->labels[v] = static_cast<std::uint8_t>(RegionLabel::Hair);
        continue;
      }
      if (!head_labels) continue;
      const SurfaceHit hit = head_query.closest_point(p);
      if (!hit.valid()) continue;
      int corner = 0;
      hit.barycentric.maxCoeff(&corner);
      int c = 0;
      for (const auto vh : head.mesh.fv_range(TriMesh::FaceHandle(hit.face))) {
        if (c++ == corner) {
          surface->labels[v] = head.labels[static_cast<std::size_t>(vh.idx())];
          break;
        }
      }
    }
  });
}

}  // namespace

HairVolume build_hair_volume(const MeshData& head, const StrandSetData& strands,
                             const HairVolumeOptions& options) {
  check_options(options);
  const std::string problem = strands.validate();
  if (!problem.empty()) throw std::invalid_argument("build_hair_volume: strands: " + problem);
  if (strands.point_count() == 0) throw std::invalid_argument("build_hair_volume: no strands");
  if (head.mesh.n_faces() == 0) throw std::invalid_argument("build_hair_volume: empty head mesh");

  // The head is borrowed for the duration of the build only.
  SurfaceQuery head_query(
      {SurfaceMesh{std::shared_ptr<const MeshData>(std::shared_ptr<const MeshData>(), &head)}});
  if (!head_query.is_closed(0))
    throw std::invalid_argument(
        "build_hair_volume: the head mesh is not closed (it has boundary "
        "edges), so it has no inside");
  Vec3 head_lo, head_hi;
  head_box(head, &head_lo, &head_hi);
  const Lattice g = volume_lattice(head_lo, head_hi, strands, options);
  const std::size_t N = g.nodes();

  const Mask head_in = inside_head(head_query, g, head_lo, head_hi);
  const Mask strand = strand_cells(strands, g);
  const Mask solid = hair_solid(strand, head_in, g, options.closing_radius / g.h);

  HairVolume volume;
  volume.head_distance.allocate(g.origin, g.h, g.n[0], g.n[1], g.n[2]);
  float* head_d = volume.head_distance.values.get();
  std::vector<float> hair_d(N);
  hair_and_head_distances(solid, head_in, g, head_query, options, hair_d.data(), head_d);

  // Outer surface: hair solid united with the head. Zero values would pinch the surface through
  // a node; they are nudged outside.
  ScalarGrid outer;
  outer.allocate(g.origin, g.h, g.n[0], g.n[1], g.n[2]);
  volume.field.allocate(g.origin, g.h, g.n[0], g.n[1], g.n[2]);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, N, 1 << 14), [&](const auto& r) {
    for (std::size_t n = r.begin(); n < r.end(); ++n) {
      float o = std::min(hair_d[n], head_d[n]);
      if (o == 0.0f) o = 1e-9f;
      outer.values[n] = o;
      volume.field.values[n] = std::max(hair_d[n], -head_d[n]);
    }
  });
  keep_one_piece(g, outer.values.get(), volume.field.values.get());
  field_cell_maxima(g, &volume);
  // Every boundary node is outside both parts (the padding exceeds closing radius + margin).
  const IsoSurface iso = extract_iso_surface(outer);
  std::shared_ptr<MeshData> surface = surface_mesh(iso);
  label_surface(iso, g, hair_d, head, head_query, volume, surface.get());
  surface->update_normals();
  volume.surface = std::move(surface);
  return volume;
}

bool is_inside_hair_volume(const HairVolume& volume, const Vec3& p) {
  if (volume.field.empty() || !volume.field.contains(p)) return false;
  return volume.field.sample(p) < 0.0f;
}

double hair_volume_inside_fraction(const HairVolume& volume, const StrandSetData& strands,
                                   bool skip_roots) {
  const std::size_t S = strands.strand_count();
  struct Count {
    std::size_t inside = 0, total = 0;
  };
  const Count c = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, S, 64), Count{},
      [&](const auto& r, Count acc) {
        for (std::size_t s = r.begin(); s < r.end(); ++s)
          for (std::uint32_t i = strands.offsets[s] + (skip_roots ? 1 : 0);
               i < strands.offsets[s + 1]; ++i) {
            ++acc.total;
            acc.inside += is_inside_hair_volume(volume, strands.positions.row(i).transpose());
          }
        return acc;
      },
      [](Count a, const Count& b) {
        a.inside += b.inside;
        a.total += b.total;
        return a;
      });
  return c.total == 0 ? 1.0 : static_cast<double>(c.inside) / static_cast<double>(c.total);
}

}  // namespace ss::geom
