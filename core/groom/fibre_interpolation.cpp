#include "core/groom/fibre_interpolation.hpp"

#include "core/groom/root_triangulation.hpp"
#include "core/memory/huge_pages.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

namespace ss::groom {

namespace {

using Vec3 = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3f;

constexpr float kSameRoot = 1e-7f;  // metres: a root this close to a guide root is that guide's
constexpr int kMaxKnots = 64;

// Any unit vector perpendicular to unit d.
Vec3 perpendicular(const Vec3& d) {
  const Vec3 a = std::abs(d.x()) < 0.6f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return (a - a.dot(d) * d).normalized();
}

struct Cloud {
  const PointMatrix* points = nullptr;
  std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(points->rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t d) const {
    return (*points)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d));
  }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Cloud, float>, Cloud, 3,
                                        std::uint32_t>;

// Stereographic projection from the field's pole onto the plane through the centre.
Eigen::Vector2d stereographic(const ScalpFrameField& field, const Vec3& p) {
  const Eigen::Vector3d q = field.pole.cast<double>(), e1 = field.along.cast<double>();
  const Eigen::Vector3d e2 = q.cross(e1);
  Eigen::Vector3d u = (p - field.centre).cast<double>();
  const double len = u.norm();
  u = len > 0 ? Eigen::Vector3d(u / len) : Eigen::Vector3d(-q);
  const double denom = std::max(1.0 - u.dot(q), 1e-9);
  return Eigen::Vector2d(u.dot(e1), u.dot(e2)) / denom;
}

// Inverse (squared) distance weights from squared distances sorted ascending.
void distance_weights(const float* d2, int k, bool squared, float* w) {
  if (std::sqrt(d2[0]) <= kSameRoot) {
    w[0] = 1.0f;
    for (int i = 1; i < k; ++i) w[i] = 0.0f;
    return;
  }
  double sum = 0;
  double v[FibreBinding::kMaxGuides];
  for (int i = 0; i < k; ++i) {
    const double d = std::max(std::sqrt(static_cast<double>(d2[i])), 1e-12);
    v[i] = squared ? 1.0 / (d * d) : 1.0 / d;
    sum += v[i];
  }
  for (int i = 0; i < k; ++i) w[i] = static_cast<float>(v[i] / sum);
}

// Resamples polyline `in` (n points) to `m` points uniformly in arc length into `out`.
void resample(const float* in, std::size_t n, std::uint32_t m, float* out) {
  std::vector<double> arc(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) {
    const Vec3 a(in[3 * i - 3], in[3 * i - 2], in[3 * i - 1]),
        b(in[3 * i], in[3 * i + 1], in[3 * i + 2]);
    arc[i] = arc[i - 1] + static_cast<double>((b - a).norm());
  }
  const double total = arc.back();
  std::size_t seg = 0;
  for (std::uint32_t k = 0; k < m; ++k) {
    if (n == 1 || !(total > 0)) {
      std::copy(in, in + 3, out + 3 * k);
      continue;
    }
    if (k + 1 == m) {
      std::copy(in + 3 * (n - 1), in + 3 * n, out + 3 * k);
      continue;
    }
    const double s = total * static_cast<double>(k) / static_cast<double>(m - 1);
    while (seg + 2 < n && arc[seg + 1] < s) ++seg;
    const double span = arc[seg + 1] - arc[seg];
    const double t = span > 0 ? std::clamp((s - arc[seg]) / span, 0.0, 1.0) : 0.0;
    for (int d = 0; d < 3; ++d)
      out[3 * k + d] = static_cast<float>((1.0 - t) * in[3 * seg + d] + t * in[3 * seg + 3 + d]);
  }
}

// Keeps points inside a hair volume. Most points lie in cells whose corners are all well
// inside (HairVolume::field_cell_max), which settles them with one load; the others are sampled
// and, when outside or within the margin, moved down the field's gradient.
class Containment {
 public:
  Containment(const geom::HairVolume& volume, float margin)
      : field_(volume.field),
        cell_max_(volume.field_cell_max.size() == volume.field.node_count()
                      ? volume.field_cell_max.data()
                      : nullptr),
        origin_(volume.field.origin),
        inv_(1.0f / volume.field.spacing),
        last_(static_cast<float>(volume.field.nx - 1), static_cast<float>(volume.field.ny - 1),
              static_cast<float>(volume.field.nz - 1)),
        sy_(static_cast<std::size_t>(volume.field.nx)),
        sz_(sy_ * static_cast<std::size_t>(volume.field.ny)),
        margin_(margin) {}

  void apply(Vec3& p) const {
    if (cell_max_) {
      const Vec3 u = (p - origin_) * inv_;
      if (u.x() >= 0 && u.y() >= 0 && u.z() >= 0 && u.x() < last_.x() && u.y() < last_.y() &&
          u.z() < last_.z()) {
        const std::size_t n = static_cast<std::size_t>(u.x()) +
                              sy_ * static_cast<std::size_t>(u.y()) +
                              sz_ * static_cast<std::size_t>(u.z());
        if (cell_max_[n] <= -margin_) return;
      }
    }
    float v = field_.sample(p);
    for (int it = 0; it < 4 && v > -margin_; ++it) {
      if (!field_.contains(p)) p = field_.clamp(p);
      Vec3 g;
      v = field_.sample(p, &g);
      if (v <= -margin_) break;
      const float g2 = g.squaredNorm();
      if (!(g2 > 1e-12f)) break;
      p -= ((v + margin_) / g2) * g;
      v = field_.sample(p);
    }
  }

 private:
  const geom::ScalarGrid& field_;
  const float* cell_max_;
  Vec3 origin_;
  float inv_;
  Vec3 last_;
  std::size_t sy_, sz_;
  float margin_;
};

void check(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("interpolate_fibres: ") + what);
}

}  // namespace

const char* fibre_weighting_name(FibreWeighting weighting) {
  switch (weighting) {
    case FibreWeighting::InverseDistance:
      return "inverse-distance";
    case FibreWeighting::InverseSquaredDistance:
      return "inverse-squared";
    case FibreWeighting::Barycentric:
      return "barycentric";
  }
  return "unknown";
}

bool parse_fibre_weighting(const std::string& name, FibreWeighting* weighting) {
  for (FibreWeighting w : {FibreWeighting::InverseDistance, FibreWeighting::InverseSquaredDistance,
                           FibreWeighting::Barycentric})
    if (name == fibre_weighting_name(w)) {
      if (weighting) *weighting = w;
      return true;
    }
  return false;
}

ScalpFrameField fit_scalp_frame_field(const PointMatrix& points, const Vec3& face_direction,
                                      const Vec3& up) {
  if (points.rows() == 0 || !points.allFinite())
    throw std::invalid_argument("fit_scalp_frame_field: no points, or non-finite points");
  if (!face_direction.allFinite() || !up.allFinite() || !(face_direction.norm() > 0) ||
      !(up.norm() > 0))
    throw std::invalid_argument("fit_scalp_frame_field: zero or non-finite direction");
  ScalpFrameField field;
  field.pole = face_direction.normalized();
  Vec3 along = up - up.dot(field.pole) * field.pole;
  if (!(along.norm() > 1e-3f * up.norm()))
    throw std::invalid_argument("fit_scalp_frame_field: up is parallel to the face direction");
  field.along = along.normalized();

  // Algebraic sphere fit around the centroid: |x|^2 = 2 c.x + k.
  const Eigen::Vector3d centroid = points.cast<double>().colwise().mean().transpose();
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  double spread = 0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    const Eigen::Vector3d x = points.row(i).cast<double>().transpose() - centroid;
    const Eigen::Vector4d row(2 * x.x(), 2 * x.y(), 2 * x.z(), 1.0);
    A += row * row.transpose();
    b += row * x.squaredNorm();
    spread = std::max(spread, x.norm());
  }
  const Eigen::Vector4d sol = A.ldlt().solve(b);
  const Eigen::Vector3d c = sol.head<3>();
  const double r2 = sol[3] + c.squaredNorm();
  const bool good = sol.allFinite() && r2 > 0 && std::sqrt(r2) < 100.0 * std::max(spread, 1e-6) &&
                    points.rows() >= 4;
  field.centre = (good ? Eigen::Vector3d(centroid + c) : centroid).cast<float>();
  return field;
}

Mat3 root_frame(const ScalpFrameField& field, const Vec3& root, const Vec3& normal) {
  Vec3 n = normal;
  const float nn = n.norm();
  n = nn > 0 && std::isfinite(nn) ? Vec3(n / nn) : Vec3(0, 1, 0);
  Vec3 u = root - field.centre;
  const float ul = u.norm();
  u = ul > 0 ? Vec3(u / ul) : n;
  const Vec3& q = field.pole;
  const Vec3& e = field.along;
  const Vec3 v = (1.0f - u.dot(q)) * e + u.dot(e) * (q - u);
  Vec3 t = v - v.dot(n) * n;
  const float tl = t.norm();
  t = tl > 1e-6f ? Vec3(t / tl) : perpendicular(n);
  Mat3 frame;
  frame.col(0) = t;
  frame.col(1) = n.cross(t);
  frame.col(2) = n;
  return frame;
}

GuideShapes prepare_guides(const StrandSetData& guides, const PointMatrix& root_normals,
                           const ScalpFrameField& field, std::uint32_t points) {
  const std::string problem = guides.validate();
  if (!problem.empty()) throw std::invalid_argument("prepare_guides: " + problem);
  const std::size_t G = guides.strand_count();
  if (G == 0) throw std::invalid_argument("prepare_guides: no guides");
  if (points < 2 || points > 65535)
    throw std::invalid_argument("prepare_guides: points must be in [2, 65535]");
  if (static_cast<std::size_t>(root_normals.rows()) != G)
    throw std::invalid_argument("prepare_guides: " + std::to_string(root_normals.rows()) +
                                " root normals for " + std::to_string(G) + " guides");
  GuideShapes out;
  out.points = points;
  out.roots.resize(static_cast<Eigen::Index>(G), 3);
  out.frames.resize(G);
  out.world.resize(static_cast<Eigen::Index>(G * points), 3);
  out.local.resize(static_cast<Eigen::Index>(G * points), 3);
  out.lengths.resize(static_cast<Eigen::Index>(G));
  for (std::size_t g = 0; g < G; ++g) {
    const std::uint32_t n = guides.strand_size(g);
    if (n == 0)
      throw std::invalid_argument("prepare_guides: guide " + std::to_string(g) + " is empty");
    const Vec3 normal = root_normals.row(static_cast<Eigen::Index>(g)).transpose();
    if (!normal.allFinite() || !(normal.norm() > 1e-6f))
      throw std::invalid_argument("prepare_guides: guide " + std::to_string(g) +
                                  " has a zero or non-finite root normal");
    const float* src = guides.positions.data() + 3 * static_cast<std::size_t>(guides.offsets[g]);
    float* dst = out.world.data() + 3 * g * points;
    if (n == points)
      std::copy(src, src + 3 * points, dst);
    else
      resample(src, n, points, dst);
    const Vec3 root(dst[0], dst[1], dst[2]);
    out.roots.row(static_cast<Eigen::Index>(g)) = root.transpose();
    const Mat3 frame = root_frame(field, root, normal);
    out.frames[g] = frame;
    float length = 0;
    for (std::uint32_t k = 0; k < points; ++k) {
      const Eigen::Index row = static_cast<Eigen::Index>(g * points + k);
      const Vec3 p = out.world.row(row).transpose();
      out.local.row(row) = (frame.transpose() * (p - root)).transpose();
      if (k > 0) length += (p - Vec3(out.world.row(row - 1).transpose())).norm();
    }
    out.lengths[static_cast<Eigen::Index>(g)] = length;
  }
  return out;
}

bool FibreBinding::matches(const PointMatrix& roots, const BindingOptions& other) const {
  return other.weighting == options.weighting && other.neighbours == options.neighbours &&
         roots.rows() == guide_roots.rows() && roots == guide_roots;
}

FibreBinding bind_fibres(const ScalpSamples& roots, const PointMatrix& guide_roots,
                         const ScalpFrameField& field, const BindingOptions& options) {
  const std::size_t G = static_cast<std::size_t>(guide_roots.rows());
  if (G == 0) throw std::invalid_argument("bind_fibres: no guides");
  if (options.neighbours < 1 || options.neighbours > FibreBinding::kMaxGuides)
    throw std::invalid_argument("bind_fibres: neighbours must be in [1, 4]");
  if (!guide_roots.allFinite() || !roots.positions.allFinite() || !roots.normals.allFinite())
    throw std::invalid_argument("bind_fibres: non-finite roots");
  if (roots.positions.rows() != static_cast<Eigen::Index>(roots.size()) ||
      roots.normals.rows() != static_cast<Eigen::Index>(roots.size()))
    throw std::invalid_argument("bind_fibres: root arrays of different sizes");
  const std::size_t S = roots.size();
  const int k =
      static_cast<int>(std::min<std::size_t>(G, static_cast<std::size_t>(options.neighbours)));

  FibreBinding b;
  b.options = options;
  b.guide_roots = guide_roots;
  b.guides.resize(S);
  b.weights.resize(S);
  b.nearest.resize(S);
  b.frames.resize(S);

  Cloud cloud{&b.guide_roots};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(8));
  tree.buildIndex();

  const bool barycentric = options.weighting == FibreWeighting::Barycentric && G >= 3;
  Triangulation2 tri;
  if (barycentric) {
    std::vector<Eigen::Vector2d> plane(G);
    for (std::size_t g = 0; g < G; ++g)
      plane[g] = stereographic(field, guide_roots.row(static_cast<Eigen::Index>(g)).transpose());
    tri = delaunay_triangulation(plane);
  }
  const bool squared = options.weighting == FibreWeighting::InverseSquaredDistance;
  // The IDW fallback of the barycentric option always uses four neighbours.
  const int k_search = barycentric ? static_cast<int>(std::min<std::size_t>(G, 4)) : k;

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 256), [&](const auto& r) {
    std::uint32_t idx[FibreBinding::kMaxGuides];
    float d2[FibreBinding::kMaxGuides];
    for (std::size_t s = r.begin(); s < r.end(); ++s) {
      const Vec3 p = roots.positions.row(static_cast<Eigen::Index>(s)).transpose();
      const Vec3 n = roots.normals.row(static_cast<Eigen::Index>(s)).transpose();
      b.frames[s] = root_frame(field, p, n);
      const std::size_t found =
          tree.knnSearch(p.data(), static_cast<std::size_t>(k_search), idx, d2);
      auto& gi = b.guides[s];
      auto& wi = b.weights[s];
      gi.fill(idx[0]);
      wi.fill(0.0f);
      b.nearest[s] = idx[0];
      const int m = static_cast<int>(found);
      bool done = false;
      if (barycentric && std::sqrt(d2[0]) > kSameRoot) {
        Eigen::Vector3d w;
        const int start = tri.vertex_triangle[idx[0]];
        const int t = locate_triangle(tri, stereographic(field, p), std::max(start, 0), &w);
        if (t >= 0) {
          for (int c = 0; c < 3; ++c) {
            gi[c] = static_cast<std::uint32_t>(tri.triangles[t][c]);
            wi[c] = static_cast<float>(std::max(w[c], 0.0));
          }
          const float sum = wi[0] + wi[1] + wi[2];
          for (int c = 0; c < 3; ++c) wi[c] /= sum;
          done = true;
        }
      }
      if (!done) {
        const int use = barycentric ? m : std::min(m, k);
        float w[FibreBinding::kMaxGuides];
        distance_weights(d2, use, squared, w);
        for (int i = 0; i < use; ++i) {
          gi[i] = idx[i];
          wi[i] = w[i];
        }
      }
    }
  });
  return b;
}

namespace {

// interpolate_fibres' argument checks: sizes that agree, options in range, guides that exist.
void check_fibre_args(const ScalpSamples& roots, const FibreBinding& binding,
                      const GuideShapes& guides, const FibreOptions& options) {
  const std::size_t S = roots.size();
  const std::uint32_t N = options.points;
  check(N >= 2 && N <= 65535, "points must be in [2, 65535]");
  check(guides.points == N, "guide shapes have a different point count");
  check(binding.size() == S, "binding made for a different root count");
  check(static_cast<std::size_t>(binding.guide_roots.rows()) == guides.size(),
        "binding made for a different guide count");
  check(roots.positions.rows() == static_cast<Eigen::Index>(S) &&
            roots.normals.rows() == static_cast<Eigen::Index>(S),
        "root arrays of different sizes");
  check(std::isfinite(options.clump) && options.clump >= 0 && options.clump <= 1,
        "clump must be in [0, 1]");
  check(std::isfinite(options.clump_profile) && options.clump_profile > 0,
        "clump_profile must be > 0");
  check(std::isfinite(options.frizz) && options.frizz >= 0 && options.frizz < 1,
        "frizz must be in [0, 1) m");
  check(std::isfinite(options.frizz_wavelength) && options.frizz_wavelength > 1e-5f,
        "frizz_wavelength must be > 0.01 mm");
  check(std::isfinite(options.length_variation) && options.length_variation >= 0 &&
            options.length_variation < 1,
        "length_variation must be in [0, 1)");
  check(std::isfinite(options.containment_margin) && options.containment_margin >= 0,
        "containment_margin must be >= 0");
  check(S * N <= 0xffffffffull, "too many points");
  const std::size_t G = guides.size();
  for (std::size_t s = 0; s < S; ++s)
    for (int i = 0; i < FibreBinding::kMaxGuides; ++i)
      if (binding.guides[s][i] >= G || binding.nearest[s] >= G)
        throw std::invalid_argument("interpolate_fibres: binding refers to a missing guide");
}

// A fibre's guides with a positive weight: their local curves, weights and the blended length.
struct FibreGuides {
  int used = 0;
  const float* L[FibreBinding::kMaxGuides];
  float W[FibreBinding::kMaxGuides];
  float length = 0;
};

FibreGuides fibre_guides(const FibreBinding& binding, const GuideShapes& guides, std::size_t s) {
  const std::uint32_t N = guides.points;
  const auto& gi = binding.guides[s];
  const auto& wi = binding.weights[s];
  FibreGuides f;
  for (int i = 0; i < FibreBinding::kMaxGuides; ++i) {
    if (!(wi[i] > 0)) continue;
    f.L[f.used] = guides.local.data() + 3 * static_cast<std::size_t>(gi[i]) * N;
    f.W[f.used] = wi[i];
    f.length += wi[i] * guides.lengths[static_cast<Eigen::Index>(gi[i])];
    ++f.used;
  }
  return f;
}

// A fibre's random length scale and frizz knots, from the fibre's own stream (so fibres do not
// depend on the threads): one draw for the length, then three per knot.
struct FibreNoise {
  float scale = 1.0f;
  int knot_count = 0;
  Vec3 knots[kMaxKnots];
};

void draw_noise(const FibreOptions& options, std::size_t s, float length, FibreNoise* n) {
  n->scale = 1.0f;
  n->knot_count = 0;
  const bool frizz = options.frizz > 0;
  const bool vary = options.length_variation > 0;
  if (!(vary || frizz)) return;
  synthetic::Rng rng(options.seed, static_cast<std::uint64_t>(s));
  const float u = rng.symmetric();
  if (vary) n->scale = 1.0f + options.length_variation * u;
  if (frizz) {
    const float span = length * n->scale / options.frizz_wavelength;
    n->knot_count = std::clamp(static_cast<int>(std::ceil(span)) + 2, 2, kMaxKnots);
    for (int q = 0; q < n->knot_count; ++q) {
      const float x = rng.symmetric(), y = rng.symmetric(), z = rng.symmetric();
      n->knots[q] = Vec3(x, y, z);
    }
  }
}

// The guides' blend at point k in the root frame: at guide point j = k, or with a length scale
// between guide points j and j + 1 (fraction a).
inline Vec3 blended_local(const FibreGuides& f, int j, float a) {
  float lx = 0, ly = 0, lz = 0;
  if (a == 0.0f) {
    for (int i = 0; i < f.used; ++i) {
      const float* q = f.L[i] + 3 * j;
      lx += f.W[i] * q[0];
      ly += f.W[i] * q[1];
      lz += f.W[i] * q[2];
    }
  } else {
    const float b = 1.0f - a;
    for (int i = 0; i < f.used; ++i) {
      const float* q = f.L[i] + 3 * j;
      lx += f.W[i] * (b * q[0] + a * q[3]);
      ly += f.W[i] * (b * q[1] + a * q[4]);
      lz += f.W[i] * (b * q[2] + a * q[5]);
    }
  }
  return Vec3(lx, ly, lz);
}

}  // namespace

StrandSetData interpolate_fibres(const ScalpSamples& roots, const FibreBinding& binding,
                                 const GuideShapes& guides, const FibreOptions& options,
                                 const geom::HairVolume* volume) {
  check_fibre_args(roots, binding, guides, options);
  const std::size_t S = roots.size();
  const std::uint32_t N = options.points;
  StrandSetData out;
  out.offsets.resize(S + 1);
  for (std::size_t s = 0; s <= S; ++s) out.offsets[s] = static_cast<std::uint32_t>(s * N);
  const auto P = static_cast<Eigen::Index>(S * N);
  out.positions.resize(P, 3);
  advise_huge_pages(out.positions.data(), sizeof(float) * 3 * static_cast<std::size_t>(P));
  out.root_normals = roots.normals;

  std::optional<Containment> contain;
  if (volume && options.contain && !volume->field.empty())
    contain.emplace(*volume, options.containment_margin);
  const bool clumping = options.clump > 0;
  const bool frizz = options.frizz > 0;
  const bool vary = options.length_variation > 0;
  const float inv_last = 1.0f / static_cast<float>(N - 1);
  const float* world = guides.world.data();

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 64), [&](const auto& range) {
    std::vector<float> profile(N, 0.0f);
    if (clumping)
      for (std::uint32_t k = 0; k < N; ++k)
        profile[k] =
            options.clump * std::pow(static_cast<float>(k) * inv_last, options.clump_profile);
    FibreNoise noise;
    for (std::size_t s = range.begin(); s < range.end(); ++s) {
      const Vec3 root = roots.positions.row(static_cast<Eigen::Index>(s)).transpose();
      const Mat3& R = binding.frames[s];
      const FibreGuides fg = fibre_guides(binding, guides, s);
      const float* clump_curve = world + 3 * static_cast<std::size_t>(binding.nearest[s]) * N;
      draw_noise(options, s, fg.length, &noise);
      const float scale = noise.scale;
      const int knot_count = noise.knot_count;
      const Vec3* knots = noise.knots;

      float* dst = out.positions.data() + 3 * s * N;
      for (std::uint32_t k = 0; k < N; ++k) {
        int j;
        float a;
        if (vary) {
          const float q = static_cast<float>(k) * scale;
          j = std::min(static_cast<int>(q), static_cast<int>(N) - 2);
          a = q - static_cast<float>(j);
        } else {
          j = static_cast<int>(k);
          a = 0.0f;
        }
        Vec3 p = root + R * blended_local(fg, j, a);
        if (k == 0) {
          p = root;  // the root never leaves the scalp
        } else {
          if (clumping) {
            const float* c = clump_curve + 3 * j;
            const Vec3 target = a == 0.0f
                                    ? Vec3(c[0], c[1], c[2])
                                    : Vec3((1 - a) * c[0] + a * c[3], (1 - a) * c[1] + a * c[4],
                                           (1 - a) * c[2] + a * c[5]);
            p += profile[k] * (target - p);
          }
          if (frizz) {
            const float t = static_cast<float>(k) * inv_last;
            const float x = t * static_cast<float>(knot_count - 1);
            const int q = std::min(static_cast<int>(x), knot_count - 2);
            const float f = x - static_cast<float>(q);
            const float sm = f * f * (3.0f - 2.0f * f);
            const Vec3 nz = knots[q] + sm * (knots[q + 1] - knots[q]);
            p += (options.frizz * t) * (R * nz);
          }
          if (contain) contain->apply(p);
        }
        dst[3 * k] = p.x();
        dst[3 * k + 1] = p.y();
        dst[3 * k + 2] = p.z();
      }
    }
  });
  return out;
}

}  // namespace ss::groom
