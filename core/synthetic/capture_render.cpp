#include "core/synthetic/capture_render.hpp"

#include "core/memory/huge_pages.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

namespace ss::synthetic {

namespace {

using Vec2 = Eigen::Vector2f;
using Vec3 = Eigen::Vector3f;

constexpr int kTile = 32;        // tile side in pixels
constexpr int kBlock = 8;        // side of the sample blocks that cull hidden segments
constexpr float kNear = 1e-3f;   // near plane, metres
constexpr int kMaxSide = 16384;  // as PNG files allow
constexpr std::uint32_t kNone = 0xffffffffu;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kPi = static_cast<float>(M_PI);
// Keeps the strand stream apart from the streams the hairstyle grower draws from the same seed.
constexpr std::uint64_t kStrandSalt = 0x3c6ef372fe94f82bull;

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("render_capture: " + what);
}

bool finite3(const Eigen::Vector3f& v) {
  return v.allFinite();
}

void check_options(const CaptureRenderOptions& o) {
  const auto finite = [](float v) { return std::isfinite(v); };
  if (o.samples < 1 || o.samples > 8) fail("samples must be in [1, 8]");
  if (!(finite(o.strand_width) && o.strand_width >= 0.05f && o.strand_width <= 16))
    fail("strand_width must be in [0.05, 16] pixels");
  if (!(finite(o.depth_bias) && o.depth_bias >= 0 && o.depth_bias < 0.1f))
    fail("depth_bias must be in [0, 0.1) m");
  if (!(finite(o.albedo_jitter) && o.albedo_jitter >= 0 && o.albedo_jitter < 1))
    fail("albedo_jitter must be in [0, 1)");
  if (!(finite(o.edge_darkening) && o.edge_darkening >= 0 && o.edge_darkening <= 1))
    fail("edge_darkening must be in [0, 1]");
  for (float v : {o.shift_jitter, o.diffuse, o.primary_specular, o.primary_shift,
                  o.secondary_specular, o.secondary_shift, o.ambient})
    if (!finite(v)) fail("shading parameters must be finite");
  if (o.diffuse < 0 || o.primary_specular < 0 || o.secondary_specular < 0 || o.ambient < 0 ||
      o.shift_jitter < 0)
    fail("diffuse, specular, ambient and shift_jitter must be >= 0");
  for (int e : {o.primary_exponent, o.secondary_exponent})
    if (e < 2 || e > 1024 || e % 2 != 0) fail("highlight exponents must be even, in [2, 1024]");
  for (const Vec3* c : {&o.hair_color, &o.skin_albedo, &o.background})
    if (!finite3(*c) || c->minCoeff() < 0 || c->maxCoeff() > 1)
      fail("colours must be linear RGB in [0, 1]");
  for (const CaptureLight& l : o.lights)
    if (!finite3(l.direction) || !finite3(l.color) || l.direction.norm() < 1e-6f ||
        l.color.minCoeff() < 0)
      fail("lights need a non-zero finite direction and a finite non-negative colour");
}

// The camera, scaled to sample units, with its lens distortion.
struct Lens {
  Eigen::Matrix3f r;
  Vec3 t;
  float fx = 0, fy = 0, cx = 0, cy = 0;
  bool distorted = false;
  float k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  float max_r2 = kInf;  // squared normalised radius up to which the distortion is used

  Vec3 to_camera(const Vec3& w) const { return r * w + t; }
  // Sample coordinates of a camera-space point in front of the near plane; false where the lens
  // model gives no meaningful position.
  bool to_samples(const Vec3& c, Vec2* s) const { return to_samples(c, 1 / c.z(), s); }
  // The same with w = 1 / c.z() given.
  bool to_samples(const Vec3& c, float w, Vec2* s) const {
    float x = c.x() * w, y = c.y() * w;
    if (distorted) {
      const float r2 = x * x + y * y;
      if (!(r2 <= max_r2)) return false;
      const float radial = 1 + r2 * (k1 + r2 * k2);
      const float xd = x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      const float yd = y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      x = xd;
      y = yd;
    }
    *s = Vec2(fx * x + cx, fy * y + cy);
    return std::isfinite(s->x()) && std::isfinite(s->y());
  }
};

Lens make_lens(const Camera& cam, int k) {
  const std::string who = "camera '" + cam.name + "': ";
  if (cam.width < 1 || cam.height < 1 || cam.width > kMaxSide || cam.height > kMaxSide)
    fail(who + "image size " + std::to_string(cam.width) + " x " + std::to_string(cam.height) +
         " outside [1, " + std::to_string(kMaxSide) + "]");
  for (double v : {cam.fx, cam.fy, cam.cx, cam.cy})
    if (!std::isfinite(v)) fail(who + "non-finite intrinsics");
  if (!(cam.fx > 0 && cam.fy > 0)) fail(who + "focal lengths must be positive");
  if (!cam.rotation.coeffs().allFinite() || !(cam.rotation.norm() > 1e-12))
    fail(who + "rotation is not a finite non-zero quaternion");
  if (!cam.translation.allFinite()) fail(who + "non-finite translation");
  const int nd = camera_model_distortion_count(cam.model);
  if (static_cast<int>(cam.distortion.size()) != nd)
    fail(who + camera_model_name(cam.model) + " needs " + std::to_string(nd) +
         " distortion coefficients, got " + std::to_string(cam.distortion.size()));
  for (double v : cam.distortion)
    if (!std::isfinite(v)) fail(who + "non-finite distortion coefficient");

  Lens lens;
  lens.r = cam.rotation.normalized().toRotationMatrix().cast<float>();
  lens.t = cam.translation.cast<float>();
  lens.fx = static_cast<float>(cam.fx * k);
  lens.fy = static_cast<float>(cam.fy * k);
  lens.cx = static_cast<float>(cam.cx * k);
  lens.cy = static_cast<float>(cam.cy * k);
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0;
  switch (cam.model) {
    case CameraModel::SimplePinhole:
    case CameraModel::Pinhole:
      break;
    case CameraModel::SimpleRadial:
      k1 = cam.distortion[0];
      break;
    case CameraModel::Radial:
      k1 = cam.distortion[0], k2 = cam.distortion[1];
      break;
    case CameraModel::OpenCV:
      k1 = cam.distortion[0], k2 = cam.distortion[1], p1 = cam.distortion[2],
      p2 = cam.distortion[3];
      break;
  }
  lens.distorted = k1 != 0 || k2 != 0 || p1 != 0 || p2 != 0;
  if (lens.distorted) {
    lens.k1 = static_cast<float>(k1), lens.k2 = static_cast<float>(k2);
    lens.p1 = static_cast<float>(p1), lens.p2 = static_cast<float>(p2);
    // Beyond twice the radius of the image corners, or where the radial map stops growing
    // (1 + 3 k1 q + 5 k2 q^2 = 0, q = r^2) and would fold distant points back into the image,
    // the model says nothing useful.
    double corner = 0;
    for (double u : {0.0, static_cast<double>(cam.width)})
      for (double v : {0.0, static_cast<double>(cam.height)}) {
        const double x = (u - cam.cx) / cam.fx, y = (v - cam.cy) / cam.fy;
        corner = std::max(corner, x * x + y * y);
      }
    double limit = 4 * corner;
    const double a = 5 * k2, b = 3 * k1;
    if (a == 0) {
      if (b < 0) limit = std::min(limit, -1 / b);
    } else {
      const double disc = b * b - 4 * a;
      if (disc >= 0) {
        for (double q : {(-b - std::sqrt(disc)) / (2 * a), (-b + std::sqrt(disc)) / (2 * a)})
          if (q > 0) limit = std::min(limit, q);
      }
    }
    lens.max_r2 = static_cast<float>(0.999 * limit);
  }
  return lens;
}

// A strand segment in sample coordinates with inverse depths 1/z at its ends.
struct Seg {
  float x0, y0, x1, y1, w0, w1;
  std::uint32_t strand;  // kNone: no segment starts at this point
};

// A mesh triangle in sample coordinates with inverse depths and shaded colours at its corners.
struct Tri {
  std::array<Vec2, 3> p;
  std::array<float, 3> w;
  std::array<Vec3, 3> c;
};

// Items per tile as compressed rows: tile i holds items[start[i] .. start[i + 1]). An item is
// an index in its low 32 bits and a sort key in its high 32 bits.
struct Bins {
  std::vector<std::size_t> start;
  std::vector<std::uint64_t> items;
};

struct TileGrid {
  int k = 1;                  // samples per pixel axis
  int width = 0, height = 0;  // pixels
  int nx = 0, ny = 0;         // tiles
  float span = 0;             // tile side in samples

  // Range of tiles a sample-space box touches; false when it misses the image.
  bool tiles(float xmin, float ymin, float xmax, float ymax, int* tx0, int* ty0, int* tx1,
             int* ty1) const {
    const float w = static_cast<float>(width * k), h = static_cast<float>(height * k);
    if (!(xmax >= 0 && ymax >= 0 && xmin < w && ymin < h)) return false;
    *tx0 = static_cast<int>(std::max(0.0f, xmin) / span);
    *ty0 = static_cast<int>(std::max(0.0f, ymin) / span);
    *tx1 = std::min(nx - 1, static_cast<int>(std::min(w, xmax) / span));
    *ty1 = std::min(ny - 1, static_cast<int>(std::min(h, ymax) / span));
    return true;
  }
};

// A vector of n copies of value whose pages are advised to be huge before they are first touched.
template <class T>
void fresh(std::vector<T>& v, std::size_t n, const T& value) {
  v.clear();
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
  v.assign(n, value);
}

template <class Box, class Key>
Bins make_bins(const TileGrid& grid, std::size_t count, const Box& box, const Key& key) {
  Bins bins;
  const std::size_t tiles = static_cast<std::size_t>(grid.nx) * grid.ny;
  bins.start.assign(tiles + 1, 0);
  int x0, y0, x1, y1;
  for (std::size_t i = 0; i < count; ++i)
    if (box(i, &x0, &y0, &x1, &y1))
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) ++bins.start[static_cast<std::size_t>(y) * grid.nx + x + 1];
  for (std::size_t t = 0; t < tiles; ++t) bins.start[t + 1] += bins.start[t];
  fresh(bins.items, bins.start[tiles], std::uint64_t{0});
  std::vector<std::size_t> fill(bins.start.begin(), bins.start.end() - 1);
  for (std::size_t i = 0; i < count; ++i)
    if (box(i, &x0, &y0, &x1, &y1)) {
      const std::uint64_t item = (static_cast<std::uint64_t>(key(i)) << 32) | i;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          bins.items[fill[static_cast<std::size_t>(y) * grid.nx + x]++] = item;
    }
  return bins;
}

// x^n for a small whole n by repeated squaring (cheaper than std::pow); a power of two is squaring
// alone, without the loop's branches.
float ipow(float x, int n) {
  if ((n & (n - 1)) == 0) {
    for (int m = n; m > 1; m >>= 1) x *= x;
    return x;
  }
  float result = 1;
  while (n > 0) {
    if (n & 1) result *= x;
    x *= x;
    n >>= 1;
  }
  return result;
}

struct Light {
  Vec3 l, color;
};

// Kajiya–Kay at one strand point, camera coordinates: t the unit tangent (root to tip), n the
// unit hair-shell normal (or zero), v the unit direction to the eye.
// The highlight shifts of one strand, with 1 / |t + shift n| = 1 / sqrt(1 + shift^2) (n is a unit
// vector orthogonal to t).
struct Shifts {
  float s1, s2, k1, k2;
  Shifts(float a, float b)
      : s1(a), s2(b), k1(1 / std::sqrt(1 + a * a)), k2(1 / std::sqrt(1 + b * b)) {}
};

Vec3 shade_strand(const Vec3& t, const Vec3& n, const Vec3& v, const Vec3& albedo,
                  const Shifts& shifts, const CaptureRenderOptions& o,
                  const std::vector<Light>& lights) {
  const Vec3 tint = albedo * (1 / std::max(albedo.maxCoeff(), 1e-6f));
  const bool has_normal = n.squaredNorm() > 0;
  const Vec3 t1 = has_normal ? Vec3((t + shifts.s1 * n) * shifts.k1) : t;
  const Vec3 t2 = has_normal ? Vec3((t + shifts.s2 * n) * shifts.k2) : t;
  Vec3 out = o.ambient * albedo;
  for (const Light& light : lights) {
    const float tl = t.dot(light.l);
    const float sin_tl = std::sqrt(std::max(0.0f, 1 - tl * tl));
    // Light reaches the far side of the hair volume only through other hair.
    const float shell = has_normal ? std::clamp(0.6f + 0.4f * n.dot(light.l), 0.2f, 1.0f) : 1.0f;
    Vec3 lit = albedo * (o.diffuse * sin_tl);
    Vec3 h = light.l + v;
    if (h.squaredNorm() > 1e-12f) {
      h.normalize();
      const float h1 = t1.dot(h), h2 = t2.dot(h);
      const float s1 = ipow(std::max(0.0f, 1 - h1 * h1), o.primary_exponent / 2);
      const float s2 = ipow(std::max(0.0f, 1 - h2 * h2), o.secondary_exponent / 2);
      lit += Vec3::Constant(o.primary_specular * s1) + tint * (o.secondary_specular * s2);
    }
    out += light.color.cwiseProduct(lit) * shell;
  }
  return out;
}

// Linear [0, 1] to 8-bit sRGB through a table fine enough for the darkest steps.
class SrgbTable {
 public:
  SrgbTable() {
    for (int i = 0; i < kSize; ++i) {
      const double v = static_cast<double>(i) / (kSize - 1);
      const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
      table_[static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(std::clamp(std::lround(s * 255), 0l, 255l));
    }
  }
  std::uint8_t operator()(float v) const {
    if (!(v > 0)) return 0;
    if (v >= 1) return 255;
    return table_[static_cast<std::size_t>(v * (kSize - 1) + 0.5f)];
  }

 private:
  static constexpr int kSize = 16384;
  std::array<std::uint8_t, kSize> table_;
};

// Four-lane vectors (GCC/Clang vector extensions; plain SSE2 on x86-64, scalar code elsewhere).
using V4f = float __attribute__((vector_size(16)));
using V4i = std::int32_t __attribute__((vector_size(16)));
constexpr int kLanes = 4;
constexpr V4f kLaneOffsets = {0, 1, 2, 3};
constexpr V4i kLaneIndices = {0, 1, 2, 3};
inline V4f load4(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline V4i load4(const std::uint32_t* p) {
  V4i v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline bool any(const V4i& v) {
  std::uint64_t half[2];
  std::memcpy(half, &v, sizeof half);
  return (half[0] | half[1]) != 0;
}
inline void store4(float* p, const V4f& v) {
  std::memcpy(p, &v, sizeof v);
}
inline void store4(std::uint32_t* p, const V4i& v) {
  std::memcpy(p, &v, sizeof v);
}

// Sorts items by their high 32 bits, keeping the order of equal keys (least significant digit
// radix sort, a byte a pass).
void sort_by_key(std::vector<std::uint64_t>& items, std::vector<std::uint64_t>& scratch) {
  scratch.resize(items.size());
  for (int shift = 32; shift < 64; shift += 8) {
    std::array<std::size_t, 257> count{};
    for (const std::uint64_t v : items) ++count[((v >> shift) & 255) + 1];
    if (std::find(count.begin() + 1, count.end(), items.size()) != count.end()) continue;
    for (int i = 0; i < 256; ++i) count[i + 1] += count[i];
    for (const std::uint64_t v : items) scratch[count[(v >> shift) & 255]++] = v;
    items.swap(scratch);
  }
}

// Per-tile sample buffers, reused across the tiles one task renders. Depths are kept as 1/z (larger
// is nearer), which is linear in screen space for triangles and segments alike.
struct TileBuffers {
  std::vector<float> mesh_w;  // the nearest mesh surface, 0 where there is none
  std::vector<Vec3> mesh_c;
  std::vector<float> hair_w;  // starts at the mesh's (biased) depth: a strand must be nearer
  std::vector<std::uint32_t> hair_seg;  // the segment seen, kNone for none
  std::vector<float> hair_t, hair_u2;   // where along and how far across it

  void reset(std::size_t n, bool shaded) {
    mesh_w.assign(n, 0.0f);
    hair_w.resize(n + kLanes);
    hair_seg.assign(n + kLanes, kNone);
    if (shaded) mesh_c.resize(n), hair_t.resize(n + kLanes), hair_u2.resize(n + kLanes);
  }
};

// Sample window of one tile: [x0, x1) x [y0, y1), row stride `stride`.
struct Window {
  int x0, y0, x1, y1, stride;
  std::size_t at(int x, int y) const {
    return static_cast<std::size_t>(y - y0) * stride + static_cast<std::size_t>(x - x0);
  }
};

// floor and ceil of a float well inside the int range (std::floor is a library call on baseline
// x86-64, and these run once per raster row).
inline int floor_int(float x) {
  const int i = static_cast<int>(x);
  return x < static_cast<float>(i) ? i - 1 : i;
}
inline int ceil_int(float x) {
  const int i = static_cast<int>(x);
  return x > static_cast<float>(i) ? i + 1 : i;
}

// Sample centres at integer + 0.5 whose coordinate lies in [lo, hi], clipped to [a, b).
inline bool sample_span(float lo, float hi, int a, int b, int* first, int* last) {
  if (!(lo <= hi)) return false;
  lo = std::max(lo, static_cast<float>(a) - 1);
  hi = std::min(hi, static_cast<float>(b) + 1);
  if (lo > hi) return false;
  *first = std::max(a, ceil_int(lo - 0.5f));
  *last = std::min(b - 1, floor_int(hi - 0.5f));
  return *first <= *last;
}

void raster_triangle(const Tri& tri, const Window& win, TileBuffers& buf, bool shaded) {
  int i0 = 0, i1 = 1, i2 = 2;
  const auto cross = [](const Vec2& a, const Vec2& b, const Vec2& c) {
    return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
  };
  float area = cross(tri.p[0], tri.p[1], tri.p[2]);
  if (!(std::abs(area) > 0)) return;
  if (area < 0) std::swap(i1, i2), area = -area;
  const Vec2 &a = tri.p[i0], &b = tri.p[i1], &c = tri.p[i2];
  const float inv_area = 1 / area;
  // Shared edges run in opposite directions in the two triangles; taking a sample on the edge
  // only for one direction of travel keeps it from being drawn twice or missed.
  const auto owns = [](const Vec2& from, const Vec2& to) {
    const float dy = to.y() - from.y(), dx = to.x() - from.x();
    return dy > 0 || (dy == 0 && dx < 0);
  };
  const bool own_bc = owns(b, c), own_ca = owns(c, a), own_ab = owns(a, b);
  int sy0, sy1, sx0, sx1;
  if (!sample_span(std::min({a.y(), b.y(), c.y()}), std::max({a.y(), b.y(), c.y()}), win.y0, win.y1,
                   &sy0, &sy1) ||
      !sample_span(std::min({a.x(), b.x(), c.x()}), std::max({a.x(), b.x(), c.x()}), win.x0, win.x1,
                   &sx0, &sx1))
    return;
  const float wa = tri.w[i0], wb = tri.w[i1], wc = tri.w[i2];
  // Edge functions step by a constant along a row.
  const float da = -(c.y() - b.y()), db = -(a.y() - c.y()), dc = -(b.y() - a.y());
  const float steps[3] = {da, db, dc};
  const float inv_steps[3] = {da != 0 ? 1 / da : 0, db != 0 ? 1 / db : 0, dc != 0 ? 1 / dc : 0};
  for (int sy = sy0; sy <= sy1; ++sy) {
    const Vec2 p0(static_cast<float>(sx0) + 0.5f, static_cast<float>(sy) + 0.5f);
    const float ea0 = cross(b, c, p0), eb0 = cross(c, a, p0), ec0 = cross(a, b, p0);
    // Where the row crosses the triangle, widened by a sample against rounding; the samples
    // themselves are still tested exactly.
    const float starts[3] = {ea0, eb0, ec0};
    float lo = -1, hi = static_cast<float>(sx1 - sx0) + 1;
    bool empty = false;
    for (int e = 0; e < 3; ++e) {
      if (steps[e] > 0)
        lo = std::max(lo, -starts[e] * inv_steps[e]);
      else if (steps[e] < 0)
        hi = std::min(hi, -starts[e] * inv_steps[e]);
      else if (starts[e] < 0)
        empty = true;
    }
    if (empty || !(lo <= hi)) continue;
    const int first = sx0 + std::max(0, floor_int(lo) - 1);
    const int last = std::min(sx1, sx0 + ceil_int(hi) + 1);
    for (int sx = first; sx <= last; ++sx) {
      const float step = static_cast<float>(sx - sx0);
      const float ea = ea0 + step * da, eb = eb0 + step * db, ec = ec0 + step * dc;
      if (ea < 0 || eb < 0 || ec < 0) continue;
      if ((ea == 0 && !own_bc) || (eb == 0 && !own_ca) || (ec == 0 && !own_ab)) continue;
      const float ba = ea * inv_area, bb = eb * inv_area, bc = ec * inv_area;
      const float w = ba * wa + bb * wb + bc * wc;
      const std::size_t i = win.at(sx, sy);
      if (!(w > buf.mesh_w[i])) continue;
      buf.mesh_w[i] = w;
      if (shaded)
        buf.mesh_c[i] =
            (tri.c[i0] * (ba * wa) + tri.c[i1] * (bb * wb) + tri.c[i2] * (bc * wc)) * (1 / w);
    }
  }
}

// Draws segment `id`; true when it is in front anywhere.
template <bool kShaded>
bool raster_segment(const Seg& s, std::uint32_t id, float hw, const Window& win, TileBuffers& buf) {
  bool wrote = false;
  const float dx = s.x1 - s.x0, dy = s.y1 - s.y0, dw = s.w1 - s.w0;
  const float l2 = dx * dx + dy * dy;
  const float inv_l2 = l2 > 0 ? 1 / l2 : 0;
  const float hw2 = hw * hw, inv_hw2 = 1 / hw2;
  const float box_x0 = std::min(s.x0, s.x1) - hw, box_x1 = std::max(s.x0, s.x1) + hw;
  // Rows cross the band around the centre line in x_c(y) -/+ hw L / |dy|.
  const float slope = dy != 0 ? dx / dy : 0;
  const float half = dy != 0 ? hw * std::sqrt(l2) / std::abs(dy) : kInf;
  int sy0, sy1;
  if (!sample_span(std::min(s.y0, s.y1) - hw, std::max(s.y0, s.y1) + hw, win.y0, win.y1, &sy0,
                   &sy1))
    return false;
  float* const hair_w = buf.hair_w.data();
  std::uint32_t* const hair_seg = buf.hair_seg.data();
  const V4i seg = V4i{} + static_cast<std::int32_t>(id);
  for (int sy = sy0; sy <= sy1; ++sy) {
    const float ey = static_cast<float>(sy) + 0.5f - s.y0;
    const float centre = s.x0 + ey * slope;
    int sx0, sx1;
    if (!sample_span(std::max(box_x0, centre - half), std::min(box_x1, centre + half), win.x0,
                     win.x1, &sx0, &sx1))
      continue;
    const std::size_t row = win.at(sx0, sy);
    // The span holds the capsule's chord; the exact test is the distance to the segment. Selects
    // instead of branches: whether a sample is nearer is a coin toss under heavy overdraw.
    const int n = sx1 - sx0 + 1;
    const float ex0 = static_cast<float>(sx0) + 0.5f - s.x0;
    float* const rw = hair_w + row;
    std::uint32_t* const rs = hair_seg + row;
    float* const rt = kShaded ? buf.hair_t.data() + row : nullptr;
    float* const ru = kShaded ? buf.hair_u2.data() + row : nullptr;
    const float base = ey * dy;
    // Four samples at a time; lanes past the span write back what they read (the buffers have
    // kLanes of padding, so the last row may run over its end).
    for (int j = 0; j < n; j += kLanes) {
      const V4f ex = ex0 + static_cast<float>(j) + kLaneOffsets;
      V4f t = (ex * dx + base) * inv_l2;
      t = t < 0.0f ? V4f{} : t;
      t = t > 1.0f ? V4f{} + 1.0f : t;
      const V4f qx = ex - t * dx, qy = ey - t * dy;
      const V4f d2 = qx * qx + qy * qy;
      const V4f w = s.w0 + t * dw;
      const V4f old_w = load4(rw + j);
      const V4i take = (d2 <= hw2) & (w > old_w) & (kLaneIndices < n - j);
      // Under heavy overdraw nine in ten samples are hidden: skip the stores when all four are.
      if (!any(take)) continue;
      wrote = true;
      store4(rw + j, take ? w : old_w);
      store4(rs + j, take ? seg : load4(rs + j));
      if constexpr (kShaded) {
        store4(rt + j, take ? t : load4(rt + j));
        const V4f u2 = d2 * inv_hw2;
        store4(ru + j, take ? (u2 > 1.0f ? V4f{} + 1.0f : u2) : load4(ru + j));
      }
    }
  }
  return wrote;
}

// Image direction of a segment in the orientation-map convention, NaN for a point.
float segment_angle(const Seg& s) {
  const float dx = s.x1 - s.x0, dy = s.y1 - s.y0;
  if (!(dx * dx + dy * dy > 1e-12f)) return std::numeric_limits<float>::quiet_NaN();
  float a = std::atan2(dx, dy);
  if (a < 0) a += kPi;
  if (a >= kPi) a -= kPi;
  return a;
}

// render's input checks: options, strands and their colours.
void check_render_input(const StrandSetData& strands, const CaptureRenderOptions& o) {
  check_options(o);
  if (const std::string problem = strands.validate(); !problem.empty())
    fail("invalid strands: " + problem);
  if (strands.point_count() >= kNone) fail("too many strand points");
  if (strands.colors.rows() != 0 && !strands.colors.allFinite())
    fail("invalid strands: non-finite colour");
}

// What the passes of one render share.
struct RenderSetup {
  const CaptureRenderOptions& o;
  bool shaded;
  int k;  // samples per pixel axis
  Lens lens;
  std::vector<Light> lights;
  TileGrid grid;
  float hw;  // half the strand width, in samples
};

RenderSetup render_setup(const Camera& camera, const CaptureRenderOptions& o, bool shaded) {
  const int k = o.samples;
  RenderSetup r{o, shaded, k, make_lens(camera, k), {}, {}, 0.5f * o.strand_width * float(k)};
  for (const CaptureLight& l : o.lights) r.lights.push_back({l.direction.normalized(), l.color});
  r.grid.k = k;
  r.grid.width = camera.width;
  r.grid.height = camera.height;
  r.grid.nx = (camera.width + kTile - 1) / kTile;
  r.grid.ny = (camera.height + kTile - 1) / kTile;
  r.grid.span = static_cast<float>(kTile * k);
  return r;
}

// The mesh's triangles in sample coordinates: camera-space corners, clipped against the near
// plane (Sutherland–Hodgman, one plane: at most four corners, so one or two triangles), each
// corner shaded (two-sided) when the render is.
std::vector<Tri> mesh_triangles(const RenderSetup& r, const MeshData* mesh) {
  std::vector<Tri> tris;
  if (!mesh || mesh->mesh.n_faces() == 0) return tris;
  const CaptureRenderOptions& o = r.o;
  const Lens& lens = r.lens;
  const bool shaded = r.shaded;
  const TriMesh& m = mesh->mesh;
  const std::size_t nv = m.n_vertices();
  std::vector<Vec3> cam(nv), normal(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    const TriMesh::VertexHandle vh(static_cast<int>(v));
    const auto& p = m.point(vh);
    const Vec3 world(p[0], p[1], p[2]);
    if (!world.allFinite()) fail("mesh vertex " + std::to_string(v) + " is not finite");
    cam[v] = lens.to_camera(world);
    const auto& n = m.normal(vh);
    normal[v] = lens.r * Vec3(n[0], n[1], n[2]);
  }
  const auto shade = [&](const Vec3& c, Vec3 n, const Vec3& face_n) {
    if (!(n.allFinite() && n.squaredNorm() > 0.25f)) n = face_n;
    n.normalize();
    if (n.dot(c) > 0) n = -n;  // two-sided: face the eye
    Vec3 light = Vec3::Constant(o.ambient);
    for (const Light& l : r.lights) light += l.color * std::max(0.0f, n.dot(l.l));
    return Vec3(o.skin_albedo.cwiseProduct(light));
  };
  tris.reserve(m.n_faces());
  advise_huge_pages(tris.data(), sizeof(Tri) * m.n_faces());
  struct Corner {
    Vec3 c, col;
  };
  for (const auto fh : m.faces()) {
    std::array<int, 3> idx{};
    int n = 0;
    for (const auto vh : m.fv_range(fh)) {
      if (n == 3) break;
      idx[static_cast<std::size_t>(n++)] = vh.idx();
    }
    if (n != 3) continue;
    Vec3 face_n = (cam[idx[1]] - cam[idx[0]]).cross(cam[idx[2]] - cam[idx[0]]);
    if (!(face_n.squaredNorm() > 0)) continue;
    face_n.normalize();
    std::array<Corner, 3> corners;
    for (int j = 0; j < 3; ++j)
      corners[j] = {cam[idx[j]],
                    shaded ? shade(cam[idx[j]], normal[idx[j]], face_n) : Vec3(Vec3::Zero())};
    std::array<Corner, 4> poly;
    int np = 0;
    for (int j = 0; j < 3; ++j) {
      const Corner& p = corners[j];
      const Corner& q = corners[(j + 1) % 3];
      const bool pin = p.c.z() > kNear, qin = q.c.z() > kNear;
      if (pin) poly[np++] = p;
      if (pin != qin) {
        const float u = (kNear - p.c.z()) / (q.c.z() - p.c.z());
        poly[np++] = {p.c + u * (q.c - p.c), p.col + u * (q.col - p.col)};
        poly[np - 1].c.z() = kNear;
      }
    }
    if (np < 3) continue;
    std::array<Vec2, 4> s;
    bool ok = true;
    for (int j = 0; j < np && ok; ++j) ok = lens.to_samples(poly[j].c, &s[j]);
    if (!ok) continue;
    for (int j = 1; j + 1 < np; ++j) {
      Tri t;
      for (int q = 0; q < 3; ++q) {
        const int from = q == 0 ? 0 : j + q - 1;
        t.p[q] = s[from];
        t.w[q] = 1 / poly[from].c.z();
        t.c[q] = poly[from].col;
      }
      tris.push_back(t);
    }
  }
  return tris;
}

// The strands' segments in sample coordinates (one slot per point, the strand kNone where no
// segment starts) and, when shaded, a colour per point.
struct StrandProjection {
  std::unique_ptr<Seg[]> segs;
  std::unique_ptr<Vec3[]> colors;
};

// Strand s's segments into segs, each cut at the near plane when one end is behind it.
void project_strand(const StrandSetData& strands, const Lens& lens, std::size_t s,
                    std::vector<Vec3>& cam, std::vector<Vec2>& scr, std::vector<float>& inv,
                    std::vector<char>& ok, Seg* segs) {
  const std::size_t first = strands.offsets[s], n = strands.strand_size(s);
  cam.resize(n), scr.resize(n), inv.resize(n), ok.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    cam[j] =
        lens.to_camera(strands.positions.row(static_cast<Eigen::Index>(first + j)).transpose());
    const bool ahead = cam[j].z() > kNear;
    inv[j] = ahead ? 1 / cam[j].z() : 0;
    ok[j] = ahead && lens.to_samples(cam[j], inv[j], &scr[j]);
  }
  if (n > 0) segs[first + n - 1].strand = kNone;
  for (std::size_t j = 0; j + 1 < n; ++j) {
    segs[first + j].strand = kNone;
    Vec3 a = cam[j], b = cam[j + 1];
    Vec2 sa = scr[j], sb = scr[j + 1];
    float wa = inv[j], wb = inv[j + 1];
    bool good = ok[j] && ok[j + 1];
    if (!good && (a.z() > kNear) != (b.z() > kNear)) {
      // One end behind the near plane: cut the segment there.
      const float u = (kNear - a.z()) / (b.z() - a.z());
      Vec3 cut = a + u * (b - a);
      cut.z() = kNear;
      Vec2 sc;
      if (lens.to_samples(cut, &sc)) {
        if (a.z() > kNear) {
          b = cut, sb = sc, wb = 1 / kNear;
          good = ok[j] != 0;
        } else {
          a = cut, sa = sc, wa = 1 / kNear;
          good = ok[j + 1] != 0;
        }
      }
    }
    if (!good) continue;
    segs[first + j] = {sa.x(), sa.y(), sb.x(), sb.y(), wa, wb, static_cast<std::uint32_t>(s)};
  }
}

// Strand s's colours (Kajiya–Kay per point, camera points cam): per-strand brightness and
// highlight shifts from the strand's own stream; the shell normal points away from `centre`.
void shade_strand_points(const RenderSetup& r, const StrandSetData& strands, std::size_t s,
                         const std::vector<Vec3>& cam, const Vec3& centre, Vec3* colors) {
  const CaptureRenderOptions& o = r.o;
  const std::size_t first = strands.offsets[s], n = strands.strand_size(s);
  const bool has_colors = strands.colors.rows() != 0;
  Rng rng(o.seed ^ kStrandSalt, s);
  const float bright = 1 + o.albedo_jitter * rng.symmetric();
  const float shift1 = o.primary_shift + o.shift_jitter * rng.symmetric();
  const Shifts shifts(shift1, o.secondary_shift + o.shift_jitter * rng.symmetric());
  for (std::size_t j = 0; j < n; ++j) {
    Vec3 t = n < 2        ? Vec3::Zero()
             : j == 0     ? Vec3(cam[1] - cam[0])
             : j + 1 == n ? Vec3(cam[j] - cam[j - 1])
                          : Vec3(cam[j + 1] - cam[j - 1]);
    if (t.squaredNorm() > 0) t.normalize();
    Vec3 d = cam[j] - centre;
    Vec3 normal = d - d.dot(t) * t;
    normal = normal.squaredNorm() > 1e-12f ? normal.normalized() : Vec3::Zero();
    Vec3 v = -cam[j];
    v = v.squaredNorm() > 0 ? v.normalized() : Vec3(0, 0, -1);
    const Vec3 base =
        has_colors ? Vec3(strands.colors.row(static_cast<Eigen::Index>(first + j)).transpose())
                   : o.hair_color;
    const Vec3 albedo = (base * bright).cwiseMax(0.0f).cwiseMin(1.0f);
    colors[first + j] = shade_strand(t, normal, v, albedo, shifts, o, r.lights);
  }
}

StrandProjection project_strands(const RenderSetup& r, const StrandSetData& strands) {
  const Lens& lens = r.lens;
  const std::size_t S = strands.strand_count(), P = strands.point_count();
  StrandProjection out;
  // Fresh buffers of a million entries and more: advised huge before the first touch.
  out.segs.reset(new Seg[P]);
  advise_huge_pages(out.segs.get(), sizeof(Seg) * P);
  if (r.shaded) {
    out.colors.reset(new Vec3[P]);
    advise_huge_pages(out.colors.get(), sizeof(Vec3) * P);
  }
  Vec3 centre = Vec3::Zero();  // of the roots: the hair shell's normals point away from it
  if (S > 0) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (std::size_t s = 0; s < S; ++s)
      if (strands.strand_size(s) > 0) sum += strands.root(s).cast<double>(), ++n;
    if (n > 0) centre = lens.to_camera((sum / static_cast<double>(n)).cast<float>());
  }
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S), [&](const auto& range) {
    std::vector<Vec3> cam;
    std::vector<Vec2> scr;
    std::vector<float> inv;
    std::vector<char> ok;
    for (std::size_t s = range.begin(); s != range.end(); ++s) {
      project_strand(strands, lens, s, cam, scr, inv, ok, out.segs.get());
      if (r.shaded) shade_strand_points(r, strands, s, cam, centre, out.colors.get());
    }
  });
  return out;
}

// The farthest 1/z each 8 x 8 sample block of a tile shows: exact when fresh, a lower bound
// once written to (depths only come nearer), recomputed only when the bound alone cannot hide a
// segment.
class BlockFloors {
 public:
  BlockFloors(const Window& win, const TileBuffers& buf, std::vector<float>& floor,
              std::vector<char>& stale)
      : win_(win),
        buf_(buf),
        bw_((win.x1 - win.x0 + kBlock - 1) / kBlock),
        floor_(floor),
        stale_(stale) {
    const int bh = (win.y1 - win.y0 + kBlock - 1) / kBlock;
    floor_.assign(static_cast<std::size_t>(bw_) * bh, 0.0f);
    stale_.assign(static_cast<std::size_t>(bw_) * bh, 1);
  }
  // Whether a segment whose nearest 1/z is `nearest` is hidden in block (bx, by).
  bool hides(float nearest, int bx, int by) {
    const std::size_t bi = static_cast<std::size_t>(by) * bw_ + bx;
    if (nearest <= floor_[bi]) return true;
    if (!stale_[bi]) return false;
    refresh(bi, bx, by);
    return nearest <= floor_[bi];
  }
  void written(int bx, int by) { stale_[static_cast<std::size_t>(by) * bw_ + bx] = 1; }

 private:
  void refresh(std::size_t bi, int bx, int by) {
    static_assert(kBlock % kLanes == 0);
    const int x0 = win_.x0 + bx * kBlock, x1 = std::min(win_.x1, x0 + kBlock);
    const int y0 = win_.y0 + by * kBlock, y1 = std::min(win_.y1, y0 + kBlock);
    float m = kInf;
    if (x1 - x0 == kBlock) {
      V4f m4 = V4f{} + kInf;
      for (int y = y0; y < y1; ++y) {
        const float* row = buf_.hair_w.data() + win_.at(x0, y);
        for (int x = 0; x < kBlock; x += kLanes) {
          const V4f v = load4(row + x);
          m4 = v < m4 ? v : m4;
        }
      }
      for (int l = 0; l < kLanes; ++l) m = std::min(m, m4[l]);
    } else {
      for (int y = y0; y < y1; ++y) {
        const float* row = buf_.hair_w.data() + win_.at(x0, y);
        for (int x = 0; x < x1 - x0; ++x) m = std::min(m, row[x]);
      }
    }
    floor_[bi] = m;
    stale_[bi] = 0;
  }

  const Window& win_;
  const TileBuffers& buf_;
  int bw_;
  std::vector<float>& floor_;
  std::vector<char>& stale_;
};

// Per-thread scratch of the tile pass, reused from tile to tile.
struct TileScratch {
  TileBuffers buf;
  struct Hit {
    std::uint32_t strand, seg;
    float w;
  };
  std::vector<Hit> hits;
  std::vector<std::uint64_t> order, scratch;
  std::vector<float> block_floor;
  std::vector<char> block_stale;
};

// The tile's segments, nearest first (ties in strand order); a segment behind everything its
// 8 x 8 sample blocks already show is skipped. In dense hair that is nine segments in ten.
void raster_tile_segments(const RenderSetup& r, const Bins& seg_bins, const Seg* segs, int tile,
                          const Window& win, TileScratch& ts) {
  const float hw = r.hw;
  ts.order.assign(seg_bins.items.begin() + static_cast<std::ptrdiff_t>(seg_bins.start[tile]),
                  seg_bins.items.begin() + static_cast<std::ptrdiff_t>(seg_bins.start[tile + 1]));
  sort_by_key(ts.order, ts.scratch);
  BlockFloors floors(win, ts.buf, ts.block_floor, ts.block_stale);
  for (const std::uint64_t item : ts.order) {
    const auto id = static_cast<std::uint32_t>(item);
    const Seg& sg = segs[id];
    int bx0, bx1, by0, by1;
    if (!sample_span(std::min(sg.x0, sg.x1) - hw, std::max(sg.x0, sg.x1) + hw, win.x0, win.x1, &bx0,
                     &bx1) ||
        !sample_span(std::min(sg.y0, sg.y1) - hw, std::max(sg.y0, sg.y1) + hw, win.y0, win.y1, &by0,
                     &by1))
      continue;
    bx0 = (bx0 - win.x0) / kBlock, bx1 = (bx1 - win.x0) / kBlock;
    by0 = (by0 - win.y0) / kBlock, by1 = (by1 - win.y0) / kBlock;
    const float nearest = std::max(sg.w0, sg.w1);
    bool hidden = true;
    for (int by = by0; by <= by1 && hidden; ++by)
      for (int bx = bx0; bx <= bx1 && hidden; ++bx) hidden = floors.hides(nearest, bx, by);
    if (hidden) continue;
    const bool wrote = r.shaded ? raster_segment<true>(sg, id, hw, win, ts.buf)
                                : raster_segment<false>(sg, id, hw, win, ts.buf);
    if (wrote)
      for (int by = by0; by <= by1; ++by)
        for (int bx = bx0; bx <= bx1; ++bx) floors.written(bx, by);
  }
}

// Pixel (px, py) from its k x k samples: the colour (when shaded), the body and hair masks by
// majority, and the direction of the strand seen in most samples (among equals the nearest;
// its nearest sample's segment).
void resolve_pixel(const RenderSetup& r, const StrandProjection& proj, const Window& win, int px,
                   int py, TileScratch& ts, CaptureImage* image) {
  static const SrgbTable srgb;
  const CaptureRenderOptions& o = r.o;
  const int k = r.k;
  const int kk = k * k;
  const float inv_kk = 1.0f / static_cast<float>(kk);
  const TileBuffers& buf = ts.buf;
  const Seg* segs = proj.segs.get();
  auto& hits = ts.hits;
  Vec3 sum = Vec3::Zero();
  int body = 0;
  hits.clear();
  for (int sy = py * k; sy < (py + 1) * k; ++sy)
    for (int sx = px * k; sx < (px + 1) * k; ++sx) {
      const std::size_t i = win.at(sx, sy);
      const bool on_mesh = buf.mesh_w[i] > 0;
      body += on_mesh;
      const std::uint32_t seg = buf.hair_seg[i];
      if (seg != kNone) {
        hits.push_back({segs[seg].strand, seg, buf.hair_w[i]});
        if (r.shaded) {
          const float t = buf.hair_t[i];
          sum += (proj.colors[seg] * (1 - t) + proj.colors[seg + 1] * t) *
                 (1 - o.edge_darkening * buf.hair_u2[i]);
        }
      } else if (r.shaded) {
        sum += on_mesh ? buf.mesh_c[i] : o.background;
      }
    }
  const std::size_t p = static_cast<std::size_t>(py) * image->width + px;
  if (r.shaded) {
    sum *= inv_kk;
    for (int c = 0; c < 3; ++c) image->rgb[p * 3 + c] = srgb(sum[c]);
  }
  if (2 * body > kk) image->body_mask[p] = 255;
  if (2 * static_cast<int>(hits.size()) > kk) image->hair_mask[p] = 255;
  if (hits.empty()) return;
  std::size_t best = 0;
  int best_count = 0;
  for (std::size_t a = 0; a < hits.size(); ++a) {
    int count = 0;
    std::size_t nearest = a;
    for (std::size_t b = 0; b < hits.size(); ++b)
      if (hits[b].strand == hits[a].strand) {
        ++count;
        if (hits[b].w > hits[nearest].w) nearest = b;
      }
    if (count > best_count ||
        (count == best_count &&
         (hits[nearest].w > hits[best].w ||
          (hits[nearest].w == hits[best].w && hits[nearest].strand < hits[best].strand)))) {
      best_count = count;
      best = nearest;
    }
  }
  image->direction[p] = segment_angle(segs[hits[best].seg]);
}

// One tile: its triangles, then its segments over the mesh's biased depth, then its pixels.
void render_tile(const RenderSetup& r, const std::vector<Tri>& tris, const Bins& tri_bins,
                 const StrandProjection& proj, const Bins& seg_bins, int tile, TileScratch& ts,
                 CaptureImage* image) {
  const int k = r.k;
  const int tx = tile % r.grid.nx, ty = tile / r.grid.nx;
  const int px0 = tx * kTile, py0 = ty * kTile;
  const int px1 = std::min(image->width, px0 + kTile), py1 = std::min(image->height, py0 + kTile);
  const Window win{px0 * k, py0 * k, px1 * k, py1 * k, kTile * k};
  TileBuffers& buf = ts.buf;
  buf.reset(static_cast<std::size_t>(kTile * k) * (kTile * k), r.shaded);
  for (std::size_t b = tri_bins.start[tile]; b < tri_bins.start[tile + 1]; ++b)
    raster_triangle(tris[static_cast<std::uint32_t>(tri_bins.items[b])], win, buf, r.shaded);
  // A strand shows where it is nearer than the mesh plus the bias: z < 1/mesh_w + bias.
  const float bias = r.o.depth_bias;
  for (std::size_t i = 0; i < buf.mesh_w.size(); ++i)
    buf.hair_w[i] = buf.mesh_w[i] / (1 + bias * buf.mesh_w[i]);
  raster_tile_segments(r, seg_bins, proj.segs.get(), tile, win, ts);
  for (int py = py0; py < py1; ++py)
    for (int px = px0; px < px1; ++px) resolve_pixel(r, proj, win, px, py, ts, image);
}

// One-pixel holes of the hair mask (all four neighbours in it) filled.
void fill_mask_holes(CaptureImage* image) {
  const std::vector<std::uint8_t> mask = image->hair_mask;
  const int w = image->width;
  tbb::parallel_for(tbb::blocked_range<int>(1, image->height - 1), [&](const auto& range) {
    for (int y = range.begin(); y != range.end(); ++y)
      for (int x = 1; x + 1 < w; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * w + x;
        if (!mask[p] && mask[p - 1] && mask[p + 1] && mask[p - w] && mask[p + w])
          image->hair_mask[p] = 255;
      }
  });
}

CaptureImage render(const Camera& camera, const MeshData* mesh, const StrandSetData& strands,
                    const CaptureRenderOptions& o, bool shaded) {
  check_render_input(strands, o);
  const RenderSetup r = render_setup(camera, o, shaded);
  const TileGrid& grid = r.grid;
  const float hw = r.hw;

  const std::vector<Tri> tris = mesh_triangles(r, mesh);
  const Bins tri_bins = make_bins(
      grid, tris.size(),
      [&](std::size_t i, int* x0, int* y0, int* x1, int* y1) {
        const Tri& t = tris[i];
        return grid.tiles(std::min({t.p[0].x(), t.p[1].x(), t.p[2].x()}),
                          std::min({t.p[0].y(), t.p[1].y(), t.p[2].y()}),
                          std::max({t.p[0].x(), t.p[1].x(), t.p[2].x()}),
                          std::max({t.p[0].y(), t.p[1].y(), t.p[2].y()}), x0, y0, x1, y1);
      },
      [](std::size_t) { return 0u; });

  const StrandProjection proj = project_strands(r, strands);
  const Seg* segs = proj.segs.get();
  const Bins seg_bins = make_bins(
      grid, strands.point_count(),
      [&](std::size_t i, int* x0, int* y0, int* x1, int* y1) {
        const Seg& s = segs[i];
        if (s.strand == kNone) return false;
        return grid.tiles(std::min(s.x0, s.x1) - hw, std::min(s.y0, s.y1) - hw,
                          std::max(s.x0, s.x1) + hw, std::max(s.y0, s.y1) + hw, x0, y0, x1, y1);
      },
      [&](std::size_t i) {
        // Sorting by this draws the nearest segments first: the inverse of the bits of 1/z at the
        // nearer end (positive floats order as their bits do).
        const float nearest = std::max(segs[i].w0, segs[i].w1);
        std::uint32_t bits;
        std::memcpy(&bits, &nearest, sizeof bits);
        return ~bits;
      });

  CaptureImage image;
  image.width = camera.width;
  image.height = camera.height;
  const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
  if (shaded) fresh(image.rgb, pixels * 3, std::uint8_t{0});
  fresh(image.hair_mask, pixels, std::uint8_t{0});
  fresh(image.body_mask, pixels, std::uint8_t{0});
  fresh(image.direction, pixels, std::numeric_limits<float>::quiet_NaN());
  tbb::parallel_for(tbb::blocked_range<int>(0, grid.nx * grid.ny), [&](const auto& range) {
    TileScratch ts;
    for (int tile = range.begin(); tile != range.end(); ++tile)
      render_tile(r, tris, tri_bins, proj, seg_bins, tile, ts, &image);
  });
  if (o.fill_mask_holes && camera.width >= 3 && camera.height >= 3) fill_mask_holes(&image);
  return image;
}

}  // namespace

std::vector<CaptureLight> default_capture_lights() {
  return {{Vec3(-0.45f, -0.55f, -1.0f), Vec3(0.85f, 0.83f, 0.8f)},
          {Vec3(0.8f, -0.1f, -0.7f), Vec3(0.35f, 0.36f, 0.4f)}};
}

CaptureImage render_capture(const Camera& camera, const MeshData* mesh,
                            const StrandSetData& strands, const CaptureRenderOptions& options) {
  return render(camera, mesh, strands, options, true);
}

CaptureImage render_strand_directions(const Camera& camera, const MeshData* mesh,
                                      const StrandSetData& strands,
                                      const CaptureRenderOptions& options) {
  return render(camera, mesh, strands, options, false);
}

}  // namespace ss::synthetic
