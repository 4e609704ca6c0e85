#include "core/synthetic/hairstyle.hpp"

#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "core/memory/huge_pages.hpp"

namespace ss::synthetic {

namespace {

using Vec3 = Eigen::Vector3f;

constexpr float kTwoPi = 6.28318530717958647692f;

struct ScalpFaces {
  std::vector<Vec3> p;             // 3 per face
  std::vector<Vec3> n;             // 3 per face, vertex normals
  std::vector<double> cumulative;  // running area, one per face
};

ScalpFaces collect_scalp(const MeshData& head) {
  const TriMesh& mesh = head.mesh;
  ScalpFaces out;
  double total = 0;
  const bool have_normals = mesh.has_vertex_normals();
  for (const auto fh : mesh.faces()) {
    Vec3 p[3], n[3];
    int a = 0;
    bool scalp = true;
    for (const auto vh : mesh.fv_range(fh)) {
      if (a == 3) break;
      if (head.labels[vh.idx()] != static_cast<std::uint8_t>(RegionLabel::Scalp)) scalp = false;
      const auto& q = mesh.point(vh);
      p[a] = Vec3(q[0], q[1], q[2]);
      if (have_normals) {
        const auto& m = mesh.normal(vh);
        n[a] = Vec3(m[0], m[1], m[2]);
      }
      ++a;
    }
    if (!scalp || a != 3) continue;
    const Vec3 c = (p[1] - p[0]).cross(p[2] - p[0]);
    const float area2 = c.norm();
    if (!(area2 > 0) || !std::isfinite(area2)) continue;
    for (int k = 0; k < 3; ++k) {
      if (!have_normals || !(n[k].norm() > 0.5f) || !n[k].allFinite()) n[k] = c / area2;
      out.p.push_back(p[k]);
      out.n.push_back(n[k].normalized());
    }
    total += 0.5 * static_cast<double>(area2);
    out.cumulative.push_back(total);
  }
  return out;
}

// v / |v| with one division (Eigen's normalize divides each component).
inline Vec3 unit(const Vec3& v) {
  return v * (1.0f / v.norm());
}

// Any unit vector perpendicular to unit d.
Vec3 perpendicular(const Vec3& d) {
  const Vec3 a = std::abs(d.x()) < 0.6f ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return unit(a - a.dot(d) * d);
}

float smoothstep(float e0, float e1, float x) {
  if (e1 <= e0) return x >= e1 ? 1.0f : 0.0f;
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// Combed-back flow with a centre parting: back over the top, swept outwards at the sides.
Vec3 comb_flow(const Vec3& p) {
  const float side = p.x() / (std::abs(p.x()) + 0.02f);
  return Vec3(side, 0.0f, -1.0f) * (1.0f / std::sqrt(side * side + 1.0f));
}

// Arc length of the curled curve per unit of centre-line length.
float curl_stretch(HairPreset preset, float radius, float period) {
  const float w = kTwoPi / period * radius;
  if (preset == HairPreset::Curly) return std::sqrt(1.0f + w * w);
  if (preset == HairPreset::Wavy) {
    float sum = 0;
    constexpr int n = 32;
    for (int i = 0; i < n; ++i) {
      const float c = w * std::cos(kTwoPi * (i + 0.5f) / n);
      sum += std::sqrt(1.0f + c * c);
    }
    return sum / n;
  }
  return 1.0f;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("HairParams: " + what);
}

// Every HairParams field in its range, and a labelled head: one message per mistake.
void check_params(const MeshData& head, const HairParams& params) {
  const auto finite = [](float v) { return std::isfinite(v); };
  check(params.strands >= 1 && params.strands <= 10'000'000, "strands must be in [1, 1e7]");
  check(params.points_per_strand >= 2 && params.points_per_strand <= 65535,
        "points_per_strand must be in [2, 65535]");
  check(params.strands * params.points_per_strand <= 0xffffffffull, "too many points in total");
  check(finite(params.length) && params.length > 0 && params.length < 5,
        "length must be in (0, 5) m");
  check(finite(params.length_jitter) && params.length_jitter >= 0 && params.length_jitter < 1,
        "length_jitter must be in [0, 1)");
  check(finite(params.gravity) && params.gravity >= 0, "gravity must be >= 0");
  check(finite(params.stiffness) && params.stiffness > 0, "stiffness must be > 0");
  check(finite(params.root_lift) && params.root_lift >= 0 && params.root_lift <= 1,
        "root_lift must be in [0, 1]");
  check(finite(params.comb) && params.comb >= 0, "comb must be >= 0");
  check(finite(params.curl_radius) && params.curl_radius >= 0 && params.curl_radius < 0.1f,
        "curl_radius must be in [0, 0.1) m");
  check(finite(params.curl_period) && params.curl_period >= 1e-3f, "curl_period must be >= 1 mm");
  check(finite(params.curl_jitter) && params.curl_jitter >= 0 && params.curl_jitter < 1,
        "curl_jitter must be in [0, 1)");
  check(finite(params.curl_ramp) && params.curl_ramp >= 0, "curl_ramp must be >= 0");
  check(finite(params.direction_noise) && params.direction_noise >= 0,
        "direction_noise must be >= 0");
  check(finite(params.clearance) && params.clearance >= 0 && params.clearance < 0.05f,
        "clearance must be in [0, 0.05) m");
  check(params.color.allFinite() && params.color.minCoeff() >= 0 && params.color.maxCoeff() <= 1,
        "color must be in [0, 1]");
  check(finite(params.color_jitter) && params.color_jitter >= 0 && params.color_jitter < 1,
        "color_jitter must be in [0, 1)");
  if (!head.has_labels())
    throw std::invalid_argument("grow_hairstyle: head mesh has no region labels");
}

// The collision shape is the analytic head: refuses a mesh that was not built from it (a sample
// of its vertices must lie on that surface).
void check_head_matches_shape(const MeshData& head, const HeadShape& shape) {
  const std::size_t nv = head.mesh.n_vertices();
  const std::size_t step = std::max<std::size_t>(1, nv / 64);
  for (std::size_t v = 0; v < nv; v += step) {
    const auto& q = head.mesh.point(TriMesh::VertexHandle(static_cast<int>(v)));
    const float d = shape.distance(Vec3(q[0], q[1], q[2]));
    if (!(std::abs(d) < 2e-3f))
      throw std::invalid_argument("grow_hairstyle: head mesh vertex " + std::to_string(v) +
                                  " lies " + std::to_string(d) +
                                  " m off the surface of HairParams::head (mesh built from other "
                                  "HeadParams?)");
  }
}

// S strands of N points each, allocated untouched, so the parallel loop that fills them faults
// the pages in on all threads.
StrandSetData allocate_strands(std::size_t S, std::uint32_t N) {
  StrandSetData hair;
  hair.offsets.resize(S + 1);
  for (std::size_t s = 0; s <= S; ++s) hair.offsets[s] = static_cast<std::uint32_t>(s * N);
  const auto P = static_cast<Eigen::Index>(S * N);
  hair.positions.resize(P, 3);
  hair.colors.resize(P, 3);
  hair.root_normals.resize(static_cast<Eigen::Index>(S), 3);
  advise_huge_pages(hair.positions.data(), sizeof(float) * 3 * static_cast<std::size_t>(P));
  advise_huge_pages(hair.colors.data(), sizeof(float) * 3 * static_cast<std::size_t>(P));
  return hair;
}

const Vec3 kGravityDir(0, -1, 0);
const Vec3 kHeadCentre(0, 0, -0.01f);
constexpr float kCombRange = 0.02f;  // distance from the head within which the comb acts

// What every strand of the style shares.
struct StyleContext {
  const HairParams& params;
  const HeadShape& shape;
  const ScalpFaces& scalp;
  double total_area;
  std::size_t strands;
  std::uint32_t points;
  bool curly, wavy;
};

// One strand's random draws and its root, in the order they are drawn from its generator.
struct StrandSeed {
  Vec3 root, normal;
  float length, radius, period, phase, handed;
  bool curled;
  float ds;  // centre-line step
};

// Stratified root: strand s samples its own slice of the cumulative scalp area, then a uniform
// point of that face; its normal interpolated from the face's. Then the strand's length and
// curl, jittered.
StrandSeed seed_strand(const StyleContext& c, std::size_t s, Rng& rng) {
  const ScalpFaces& scalp = c.scalp;
  const HairParams& params = c.params;
  StrandSeed r;
  const double u = (static_cast<double>(s) + rng.uniform_double()) /
                   static_cast<double>(c.strands) * c.total_area;
  const std::size_t face =
      std::min<std::size_t>(static_cast<std::size_t>(std::upper_bound(scalp.cumulative.begin(),
                                                                      scalp.cumulative.end(), u) -
                                                     scalp.cumulative.begin()),
                            scalp.cumulative.size() - 1);
  const float r1 = std::sqrt(rng.uniform()), r2 = rng.uniform();
  const float w0 = 1.0f - r1, w1 = r1 * (1.0f - r2), w2 = r1 * r2;
  r.root = w0 * scalp.p[3 * face] + w1 * scalp.p[3 * face + 1] + w2 * scalp.p[3 * face + 2];
  Vec3 normal = w0 * scalp.n[3 * face] + w1 * scalp.n[3 * face + 1] + w2 * scalp.n[3 * face + 2];
  r.normal = normal.norm() > 1e-6f ? Vec3(normal.normalized()) : scalp.n[3 * face];

  r.length = params.length * (1.0f + params.length_jitter * rng.symmetric());
  r.radius = params.curl_radius * (1.0f + params.curl_jitter * rng.symmetric());
  r.period = params.curl_period * (1.0f + params.curl_jitter * rng.symmetric());
  r.phase = kTwoPi * rng.uniform();
  r.handed = rng.uniform() < 0.5f ? -1.0f : 1.0f;
  r.curled = (c.curly || c.wavy) && r.radius > 0;
  const float stretch = r.curled ? curl_stretch(params.preset, r.radius, r.period) : 1.0f;
  r.ds = r.length / stretch / static_cast<float>(c.points - 1);
  return r;
}

// Initial direction: lifted off the scalp, along the comb flow, with a random tilt, and at
// least a little above the scalp's tangent plane.
Vec3 initial_direction(const HairParams& params, const StrandSeed& seed, Rng& rng) {
  const Vec3& normal = seed.normal;
  Vec3 flow = comb_flow(seed.root);
  flow -= flow.dot(normal) * normal;
  flow = flow.norm() > 1e-4f ? Vec3(flow.normalized()) : perpendicular(normal);
  Vec3 d = (params.root_lift * normal + (1.0f - params.root_lift) * flow).normalized();
  const Vec3 a = perpendicular(d), b = d.cross(a);
  d = (d + params.direction_noise * (rng.symmetric() * a + rng.symmetric() * b)).normalized();
  const float up = d.dot(normal);
  if (up < 0.1f) d = (d + (0.1f - up) * normal).normalized();
  return d;
}

// Centre line: gravity against stiffness, the comb while on the head, kept outside it by the
// curl radius so curls do not fold into the scalp. known[k] is the clearance of centre point k
// where it was measured, or -1.
void grow_centre_line(const StyleContext& c, const StrandSeed& seed, Vec3 d, Vec3* centre,
                      float* known) {
  const HairParams& params = c.params;
  const HeadShape& shape = c.shape;
  const float ds = seed.ds;
  centre[0] = seed.root;
  known[0] = 0.0f;
  float f_prev = 0.0f;
  Vec3 n_prev = seed.normal;
  bool touching = false;
  for (std::uint32_t k = 1; k < c.points; ++k) {
    const float s_arc = static_cast<float>(k - 1) * ds;
    const Vec3& p = centre[k - 1];
    const float bend =
        params.gravity / params.stiffness * (0.6f + 0.4f * smoothstep(0.0f, 0.03f, s_arc));
    d += ds * bend * (kGravityDir - kGravityDir.dot(d) * d);
    if (params.comb > 0 && f_prev < kCombRange) {
      Vec3 t = comb_flow(p);
      t -= t.dot(n_prev) * n_prev;
      const float w = params.comb / params.stiffness * (1.0f - f_prev / kCombRange);
      d += ds * w * (t - t.dot(d) * d);
    }
    d = unit(d);
    const float amp =
        seed.curled ? seed.radius * smoothstep(0.0f, params.curl_ramp, s_arc + ds) : 0.0f;
    const float margin = params.clearance + 0.8f * amp;
    Vec3 next = p + ds * d;
    float f = shape.distance(next);
    known[k] = f;
    if (f < margin) {
      // Sliding along the head: the normal turns slowly, so it is refreshed every 4th step.
      const Vec3 g = touching && (k & 3) != 0 ? n_prev : shape.gradient(next);
      next += (margin - f) * g;
      d = unit(next - p);
      if (d.dot(g) < 0) d = unit(d - d.dot(g) * g);
      next = p + ds * d;
      f = shape.distance(next);
      known[k] = f;
      if (f < margin) {
        next += (margin - f) * g;
        f = margin;
        known[k] = -1.0f;
      }
      n_prev = g;
      touching = true;
    } else {
      n_prev = unit(next - kHeadCentre);
      touching = false;
    }
    f_prev = f;
    centre[k] = next;
  }
}

// The strand's points: curled around the centre line in a parallel-transported frame, then
// pushed out of the head where the curl took them in. Waves keep the phase of their height, so
// neighbouring strands wave together; curls turn independently.
void curl_points(const StyleContext& c, const StrandSeed& seed, const Vec3* centre,
                 const float* known, std::size_t base, StrandSetData* hair) {
  const HairParams& params = c.params;
  const HeadShape& shape = c.shape;
  const std::uint32_t N = c.points;
  const float ds = seed.ds, radius = seed.radius;
  const bool curled = seed.curled;
  Vec3 b1 = Vec3::UnitX();
  if (curled) {
    const Vec3 t0 = (centre[1] - centre[0]).normalized();
    Vec3 around = Vec3(0, 1, 0).cross(seed.root - kHeadCentre);
    around -= around.dot(t0) * t0;
    b1 = c.wavy && around.norm() > 1e-4f ? Vec3(around.normalized()) : perpendicular(t0);
  }
  const float omega = kTwoPi / seed.period;
  for (std::uint32_t k = 0; k < N; ++k) {
    Vec3 p = centre[k];
    const float amp =
        curled ? radius * smoothstep(0.0f, params.curl_ramp, static_cast<float>(k) * ds) : 0.0f;
    if (curled && k > 0) {
      const Vec3 t = unit(k + 1 < N ? centre[k + 1] - centre[k] : centre[k] - centre[k - 1]);
      b1 = unit(b1 - b1.dot(t) * t);
      const Vec3 b2 = t.cross(b1);
      const float s_arc = static_cast<float>(k) * ds;
      if (c.curly) {
        const float angle = omega * s_arc + seed.phase;
        p += amp * (std::cos(angle) * b1 + seed.handed * std::sin(angle) * b2);
      } else {
        p += amp * std::sin(-omega * centre[k].y() + 0.25f * seed.phase) * b1;
      }
    }
    // The offset moves a point at most amp from its centre point, so a centre point measured
    // clear by more than that (10 % slack for the distance estimate) needs no second look.
    if (k > 0 && !(known[k] >= params.clearance + 1.1f * amp + 1e-4f)) {
      // Final clearance: whatever the curl did, no point ends up inside the head.
      float f = shape.distance(p);
      for (int it = 0; it < 4 && f < params.clearance; ++it) {
        p += (params.clearance - f + 1e-5f) * shape.gradient(p);
        f = shape.distance(p);
      }
    }
    hair->positions.row(static_cast<Eigen::Index>(base + k)) = p.transpose();
  }
}

// Colour: per-strand brightness and warmth, slightly lighter towards the tip.
void colour_strand(const HairParams& params, std::uint32_t N, std::size_t base, Rng& rng,
                   StrandSetData* hair) {
  const float bright = 1.0f + params.color_jitter * rng.symmetric();
  const float warm = 1.0f + 0.5f * params.color_jitter * rng.symmetric();
  const Vec3 strand_color = params.color.cwiseProduct(Vec3(warm * bright, bright, bright / warm));
  for (std::uint32_t k = 0; k < N; ++k) {
    const float t = static_cast<float>(k) / static_cast<float>(N - 1);
    const Vec3 c = (strand_color * (1.0f + 0.35f * t * t)).cwiseMin(1.0f).cwiseMax(0.0f);
    hair->colors.row(static_cast<Eigen::Index>(base + k)) = c.transpose();
  }
}

}  // namespace

const char* hair_preset_name(HairPreset preset) {
  switch (preset) {
    case HairPreset::Straight:
      return "straight";
    case HairPreset::Wavy:
      return "wavy";
    case HairPreset::Curly:
      return "curly";
  }
  return "unknown";
}

bool parse_hair_preset(const std::string& name, HairPreset* preset) {
  for (HairPreset p : {HairPreset::Straight, HairPreset::Wavy, HairPreset::Curly})
    if (name == hair_preset_name(p)) {
      if (preset) *preset = p;
      return true;
    }
  return false;
}

HairParams hair_params(HairPreset preset) {
  HairParams p;
  p.preset = preset;
  switch (preset) {
    case HairPreset::Straight:
      break;
    case HairPreset::Wavy:
      p.length = 0.30f;
      p.curl_radius = 0.008f;
      p.curl_period = 0.07f;
      p.root_lift = 0.25f;
      break;
    case HairPreset::Curly:
      p.length = 0.32f;
      p.curl_radius = 0.0075f;
      p.curl_period = 0.026f;
      p.stiffness = 0.03f;
      p.root_lift = 0.35f;
      p.curl_ramp = 0.015f;
      p.color = Eigen::Vector3f(0.075f, 0.036f, 0.018f);
      break;
  }
  return p;
}

StrandSetData grow_hairstyle(const MeshData& head, const HairParams& params) {
  check_params(head, params);
  const HeadShape shape(params.head);
  check_head_matches_shape(head, shape);
  const ScalpFaces scalp = collect_scalp(head);
  if (scalp.cumulative.empty())
    throw std::invalid_argument("grow_hairstyle: head mesh has no face labelled scalp");

  const std::size_t S = params.strands;
  const std::uint32_t N = params.points_per_strand;
  StrandSetData hair = allocate_strands(S, N);
  const StyleContext style{params,
                           shape,
                           scalp,
                           scalp.cumulative.back(),
                           S,
                           N,
                           params.preset == HairPreset::Curly,
                           params.preset == HairPreset::Wavy};
  // Each strand draws from its own generator, so the style does not depend on the threads.
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 32), [&](const auto& range) {
    std::vector<Vec3> centre(N);
    std::vector<float> known(N);
    for (std::size_t s = range.begin(); s < range.end(); ++s) {
      Rng rng(params.seed, static_cast<std::uint64_t>(s) + 1);
      const StrandSeed seed = seed_strand(style, s, rng);
      const Vec3 d = initial_direction(params, seed, rng);
      grow_centre_line(style, seed, d, centre.data(), known.data());
      const std::size_t base = static_cast<std::size_t>(s) * N;
      curl_points(style, seed, centre.data(), known.data(), base, &hair);
      hair.root_normals.row(static_cast<Eigen::Index>(s)) = seed.normal.transpose();
      colour_strand(params, N, base, rng, &hair);
    }
  });
  return hair;
}

}  // namespace ss::synthetic
