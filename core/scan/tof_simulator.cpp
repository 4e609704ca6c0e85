#include "core/scan/tof_simulator.hpp"

#include "core/geom/hair_volume.hpp"
#include "core/geom/surface_query.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "core/synthetic/random.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <memory>
#include <stdexcept>
#include <string>

namespace ss::scan {

namespace {

using Vec3 = Eigen::Vector3f;
using Vec3d = Eigen::Vector3d;

constexpr double kTwoPi = 6.283185307179586;

// Random streams, so that changing one part of the simulation leaves the others' numbers alone.
constexpr std::uint64_t kDeformStream = 1ull << 60;
constexpr std::uint64_t kFieldStream = 2ull << 60;
constexpr std::uint64_t kHeadTurnStream = 3ull << 60;
constexpr std::uint64_t kJitterStream = 3ull << 60;
constexpr std::uint64_t kNoiseStream = 4ull << 60;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("simulate_tof_capture: " + what);
}

void validate(const TofSimOptions& o) {
  require(o.views >= 1 && o.views <= 360, "views must be in 1..360");
  require(o.frames >= 1 && o.frames <= 100000, "frames must be in 1..100000");
  require(o.width >= 1 && o.width <= 4096 && o.height >= 1 && o.height <= 4096,
          "image size must be in 1x1..4096x4096");
  require(o.supersampling >= 1 && o.supersampling <= 8, "supersampling must be in 1..8");
  require(std::isfinite(o.camera_distance) && o.camera_distance > 0.3,
          "camera_distance must be finite and above 0.3 m (outside the body)");
  require(std::isfinite(o.camera_height), "camera_height must be finite");
  require(std::isfinite(o.turn_step), "turn_step must be finite");
  require(std::isfinite(o.hfov) && o.hfov > 0 && o.hfov < M_PI, "hfov must be in (0, pi)");
  require(std::isfinite(o.vfov) && o.vfov > 0 && o.vfov < M_PI, "vfov must be in (0, pi)");
  const auto nonneg = [](float v) { return std::isfinite(v) && v >= 0; };
  require(nonneg(o.depth_noise) && nonneg(o.body_bias_max) && nonneg(o.hair_bias_min) &&
              nonneg(o.hair_bias_max) && nonneg(o.hair_temporal_noise) &&
              nonneg(o.amplitude_noise) && nonneg(o.jitter_translation) &&
              nonneg(o.jitter_rotation) && nonneg(o.deformation) && nonneg(o.head_turn) &&
              nonneg(o.background_distance),
          "noise, bias, jitter, deformation, head turn and background distance must be finite and "
          ">= 0");
  require(o.head_turn <= 0.35f, "head_turn must not exceed 0.35 rad (20 degrees)");
  require(o.hair_bias_min <= o.hair_bias_max, "hair_bias_min must not exceed hair_bias_max");
  require(std::isfinite(o.reference_distance) && o.reference_distance > 0,
          "reference_distance must be positive");
  require(std::isfinite(o.min_amplitude) && o.min_amplitude > 0 && o.min_amplitude < 1,
          "min_amplitude must be in (0, 1)");
  require(std::isfinite(o.modulation_range) && o.modulation_range > 0,
          "modulation_range must be positive");
  const auto unit = [](float v) { return std::isfinite(v) && v > 0 && v <= 1; };
  require(unit(o.skin_reflectivity) && unit(o.hair_reflectivity) && unit(o.wall_reflectivity),
          "reflectivities must be in (0, 1]");
  require(o.background_distance == 0 || o.background_distance > o.camera_distance,
          "background_distance must lie behind the person (or be 0)");
}

// Standard normal pair by Box-Muller from two bit-exact uniforms.
std::pair<double, double> gaussian_pair(synthetic::Rng& rng) {
  const double u1 = 1.0 - rng.uniform_double();  // (0, 1]
  const double u2 = rng.uniform_double();
  const double r = std::sqrt(-2.0 * std::log(u1));
  return {r * std::cos(kTwoPi * u2), r * std::sin(kTwoPi * u2)};
}

// A smooth random field over the image in [0, 1]: a few plane waves of 20..80 pixel wavelength,
// roughly unit variance before it is squeezed around 0.5.
class SmoothField {
 public:
  SmoothField(std::uint64_t seed, std::uint64_t stream) {
    synthetic::Rng rng(seed, stream);
    for (auto& w : waves_) {
      const double angle = kTwoPi * rng.uniform_double();
      const double k = kTwoPi / (20.0 + 60.0 * rng.uniform_double());
      w = {k * std::cos(angle), k * std::sin(angle), kTwoPi * rng.uniform_double()};
    }
  }
  float operator()(double u, double v) const {
    double s = 0;
    for (const auto& w : waves_) s += std::sin(w[0] * u + w[1] * v + w[2]);
    s /= std::sqrt(waves_.size() / 2.0);
    return static_cast<float>(std::clamp(0.5 + 0.3 * s, 0.0, 1.0));
  }

 private:
  std::array<std::array<double, 3>, 6> waves_;
};

// The per-view low-frequency deformation: three sinusoids of world position with random
// directions and 0.5..1 m wavelengths; |displacement| <= amplitude.
class Deformation {
 public:
  Deformation(std::uint64_t seed, std::uint64_t stream, float amplitude) : amplitude_(amplitude) {
    synthetic::Rng rng(seed, stream);
    const auto unit = [&rng] {
      // Uniform on the sphere.
      const double z = 2.0 * rng.uniform_double() - 1.0, a = kTwoPi * rng.uniform_double();
      const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
      return Vec3d(s * std::cos(a), s * std::sin(a), z);
    };
    for (Term& t : terms_) {
      t.direction = unit();
      t.wave = unit() * (kTwoPi / (0.5 + 0.5 * rng.uniform_double()));
      t.phase = kTwoPi * rng.uniform_double();
    }
  }
  Vec3 displacement(const Vec3& p) const {
    Vec3d d = Vec3d::Zero();
    for (const Term& t : terms_)
      d += t.direction * std::sin(t.wave.dot(p.cast<double>()) + t.phase);
    return (d * (amplitude_ / static_cast<double>(terms_.size()))).cast<float>();
  }
  void apply(MeshData* mesh) const {
    for (const auto vh : mesh->mesh.vertices()) {
      const auto& q = mesh->mesh.point(vh);
      const Vec3 p(q[0], q[1], q[2]);
      const Vec3 moved = p + displacement(p);
      mesh->mesh.set_point(vh, TriMesh::Point(moved.x(), moved.y(), moved.z()));
    }
    mesh->update_normals();
  }

 private:
  struct Term {
    Vec3d direction, wave;
    double phase = 0;
  };
  std::array<Term, 3> terms_;
  double amplitude_;
};

// The per-view turn of the head against the torso: a person turning on a stool between views
// does not hold the neck still. A rotation by 0.5..1 x `max_angle` about a random axis through
// the head's joint on the spine (head coordinates, y up), carried fully by the head and the hair
// and faded out down the neck (smoothstep in height), so the shoulders and chest stay put.
class HeadTurn {
 public:
  HeadTurn(std::uint64_t seed, std::uint64_t stream, float max_angle) {
    synthetic::Rng rng(seed, stream);
    const double z = 2.0 * rng.uniform_double() - 1.0, a = kTwoPi * rng.uniform_double();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    axis_ = Vec3d(s * std::cos(a), s * std::sin(a), z);
    angle_ = max_angle * (0.5 + 0.5 * rng.uniform_double());
  }
  Vec3 moved(const Vec3& p) const {
    const double t = std::clamp((p.y() - kNeckBase) / (kHeadBase - kNeckBase), 0.0, 1.0);
    const double w = t * t * (3 - 2 * t);
    if (w == 0 || angle_ == 0) return p;
    const Eigen::AngleAxisd turn(w * angle_, axis_);
    return (kJoint + turn * (p.cast<double>() - kJoint)).cast<float>();
  }
  void apply(MeshData* mesh) const {
    for (const auto vh : mesh->mesh.vertices()) {
      const auto& q = mesh->mesh.point(vh);
      const Vec3 m = moved(Vec3(q[0], q[1], q[2]));
      mesh->mesh.set_point(vh, TriMesh::Point(m.x(), m.y(), m.z()));
    }
    mesh->update_normals();
  }

 private:
  // The demo bust's proportions (core/synthetic/head_mesh): the skull sits on the spine at about
  // the height of the ear lobes, behind the face; the chin ends near y = -0.12 m and the neck
  // meets the shoulders near y = -0.25 m.
  inline static const Vec3d kJoint{0.0, -0.04, -0.02};
  static constexpr double kHeadBase = -0.11, kNeckBase = -0.23;
  Vec3d axis_ = Vec3d::UnitY();
  double angle_ = 0;
};

// What one pixel sees while the person holds still, from its supersampled rays.
struct PixelReturn {
  float person_amplitude = 0;  // mean over the pixel's rays (rays missing the person count 0)
  float person_range = 0;      // amplitude-weighted radial distance including the bias, metres
  float plain_range = 0;       // the same without the bias (the surface itself)
  float hair_share = 0;        // share of the person's amplitude that came from hair
  float bias = 0;              // amplitude-weighted bias
  Vec3 point = Vec3::Zero();   // amplitude-weighted surface point, camera coordinates
  Vec3 normal = Vec3::Zero();  // amplitude-weighted unit normal facing the camera
  float wall_amplitude = 0;
  float wall_range = 0;
  std::uint8_t label = 0;
};

Eigen::Isometry3d rotation_y_about(const Vec3d& pivot, double angle) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(pivot);
  t.rotate(Eigen::AngleAxisd(angle, Vec3d::UnitY()));
  t.translate(-pivot);
  return t;
}

RegionLabel hit_label(const MeshData& mesh, const geom::SurfaceHit& hit) {
  if (!mesh.has_labels()) return RegionLabel::Unlabelled;
  // SurfaceQuery reports barycentric weights in the face's vertex order.
  std::array<int, 3> corner{};
  int c = 0;
  for (const auto vh : mesh.mesh.fv_range(TriMesh::FaceHandle(hit.face)))
    if (c < 3) corner[c++] = vh.idx();
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (hit.barycentric[i] > hit.barycentric[best]) best = i;
  return static_cast<RegionLabel>(mesh.labels[static_cast<std::size_t>(corner[best])]);
}

}  // namespace

TofIntrinsics tof_intrinsics(const TofSimOptions& o) {
  TofIntrinsics k;
  k.width = o.width;
  k.height = o.height;
  k.fx = 0.5 * o.width / std::tan(0.5 * o.hfov);
  k.fy = 0.5 * o.height / std::tan(0.5 * o.vfov);
  k.cx = 0.5 * o.width;
  k.cy = 0.5 * o.height;
  return k;
}

TofScene make_tof_scene(const TofSimOptions& o) {
  // The demo bust and its hair surface, as build_demo_scene makes them.
  TofScene scene;
  synthetic::HeadParams head_params;
  head_params.seed = o.seed;
  scene.head = synthetic::make_head_bust(head_params);
  synthetic::HairParams hair = synthetic::hair_params(o.style);
  hair.seed = o.seed;
  hair.head = head_params;
  if (o.strands > 0) hair.strands = o.strands;
  scene.surface =
      geom::build_hair_volume(scene.head, synthetic::grow_hairstyle(scene.head, hair)).surface;
  return scene;
}

TofCapture simulate_tof_capture(const TofSimOptions& o, std::vector<TofPixelTruth>* pixel_truth) {
  validate(o);
  return simulate_tof_capture(make_tof_scene(o), o, pixel_truth);
}

namespace {

// What every view and frame of one simulated capture shares.
struct TofSetup {
  const TofSimOptions& o;
  TofIntrinsics K;
  int W, H, S;
  std::size_t pixels;
  float reference_amplitude;
  double phase_per_metre;
  Eigen::Isometry3d camera;  // world to camera before the turn
  Vec3d pivot;
  Vec3 pivot_camera;
};

// The turntable: the turning axis runs vertically through the middle of the bust's footprint;
// the camera (x = world x, y = -world y, z = -world z) has its optical centre camera_distance
// in front of it.
TofSetup tof_setup(const MeshData& head, const TofSimOptions& o) {
  Vec3d lo = Vec3d::Constant(INFINITY), hi = -lo;
  for (const auto vh : head.mesh.vertices()) {
    const auto& p = head.mesh.point(vh);
    const Vec3d q(p[0], p[1], p[2]);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  const Vec3d pivot(0.5 * (lo.x() + hi.x()), o.camera_height, 0.5 * (lo.z() + hi.z()));
  Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
  camera.linear() = Vec3d(1, -1, -1).asDiagonal();
  const Vec3d eye = pivot + Vec3d(0, 0, o.camera_distance);
  camera.translation() = -(camera.linear() * eye);
  return TofSetup{o,
                  tof_intrinsics(o),
                  o.width,
                  o.height,
                  o.supersampling,
                  static_cast<std::size_t>(o.width) * o.height,
                  o.skin_reflectivity / (o.reference_distance * o.reference_distance),
                  kTwoPi / o.modulation_range,
                  camera,
                  pivot,
                  (camera * pivot).cast<float>()};
}

// One view's person in camera coordinates: the surface and the head below the hair turned and
// deformed alike (before casting), with the smooth bias fields of its body and hair.
struct ViewScene {
  std::shared_ptr<MeshData> surface, head;
  std::unique_ptr<geom::SurfaceQuery> person, skull;
  SmoothField body_field, hair_field;
};

std::unique_ptr<ViewScene> view_scene(const TofScene& scene, const TofSimOptions& o, int k,
                                      const Eigen::Isometry3d& world_to_camera) {
  const Deformation deform(o.seed, kDeformStream + static_cast<std::uint64_t>(k), o.deformation);
  auto view_surface = std::make_shared<MeshData>(*scene.surface);
  auto view_head = std::make_shared<MeshData>(scene.head);
  const HeadTurn turn(o.seed, kHeadTurnStream + static_cast<std::uint64_t>(k), o.head_turn);
  turn.apply(view_surface.get());
  turn.apply(view_head.get());
  deform.apply(view_surface.get());
  deform.apply(view_head.get());
  const Eigen::Matrix4f to_camera = world_to_camera.matrix().cast<float>();
  auto vs = std::unique_ptr<ViewScene>(
      new ViewScene{view_surface, view_head,
                    std::make_unique<geom::SurfaceQuery>(
                        std::vector<geom::SurfaceMesh>{{view_surface, to_camera, 0}}),
                    std::make_unique<geom::SurfaceQuery>(
                        std::vector<geom::SurfaceMesh>{{view_head, to_camera, 0}}),
                    SmoothField(o.seed, kFieldStream + 2 * static_cast<std::uint64_t>(k)),
                    SmoothField(o.seed, kFieldStream + 2 * static_cast<std::uint64_t>(k) + 1)});
  return vs;
}

// Pixel (u, v)'s return, from S x S rays: the person's amplitude-weighted range (with the
// body's or the hair's bias), point, normal and label, and the wall's.
PixelReturn cast_pixel(const TofSetup& c, const ViewScene& vs, int u, int v) {
  const TofSimOptions& o = c.o;
  const TofIntrinsics& K = c.K;
  const int S = c.S;
  PixelReturn px;
  const float body_bias = o.body_bias_max * vs.body_field(u + 0.5, v + 0.5);
  const float hair_bias_wanted =
      o.hair_bias_min + (o.hair_bias_max - o.hair_bias_min) * vs.hair_field(u + 0.5, v + 0.5);
  double a_sum = 0, ar_sum = 0, ar_plain = 0, a_hair = 0, a_bias = 0, w_sum = 0, wr_sum = 0;
  Vec3 p_sum = Vec3::Zero(), n_sum = Vec3::Zero();
  std::array<double, 5> label_weight{};
  for (int j = 0; j < S; ++j)
    for (int i = 0; i < S; ++i) {
      const Vec3 ray(static_cast<float>((u + (i + 0.5) / S - K.cx) / K.fx),
                     static_cast<float>((v + (j + 0.5) / S - K.cy) / K.fy), 1.0f);
      const Vec3 d = ray.normalized();
      const geom::SurfaceHit hit = vs.person->pick(Vec3::Zero(), d);
      if (hit.valid()) {
        const RegionLabel label = hit_label(*vs.surface, hit);
        const bool is_hair = label == RegionLabel::Hair;
        const float r = hit.distance;
        Vec3 n = hit.normal;
        if (n.dot(d) > 0) n = -n;
        const float cosine = std::min(1.0f, -n.dot(d));
        const float a = (is_hair ? o.hair_reflectivity : o.skin_reflectivity) * cosine / (r * r);
        float bias = body_bias;
        if (is_hair) {
          // Mixed returns come from within the hair, not from behind the scalp.
          const geom::SurfaceHit inner = vs.skull->pick(Vec3::Zero(), d);
          const float thickness = inner.valid() ? inner.distance - r : o.hair_bias_max;
          bias = std::max(o.hair_bias_min, std::min(hair_bias_wanted, thickness));
        }
        a_sum += a;
        ar_sum += a * (r + bias);
        ar_plain += a * r;
        a_bias += a * bias;
        if (is_hair) a_hair += a;
        p_sum += a * hit.point;
        n_sum += a * n;
        label_weight[std::min<std::size_t>(static_cast<std::size_t>(label), 4)] += a;
      } else if (o.background_distance > 0) {
        const float r = o.background_distance / d.z();
        const float a = o.wall_reflectivity * d.z() / (r * r);
        w_sum += a;
        wr_sum += a * r;
      }
    }
  const double n_rays = static_cast<double>(S) * S;
  if (a_sum > 0) {
    px.person_amplitude = static_cast<float>(a_sum / n_rays);
    px.person_range = static_cast<float>(ar_sum / a_sum);
    px.plain_range = static_cast<float>(ar_plain / a_sum);
    px.hair_share = static_cast<float>(a_hair / a_sum);
    px.bias = static_cast<float>(a_bias / a_sum);
    px.point = p_sum / static_cast<float>(a_sum);
    px.normal = n_sum.normalized();
    px.label = static_cast<std::uint8_t>(
        std::max_element(label_weight.begin(), label_weight.end()) - label_weight.begin());
  }
  if (w_sum > 0) {
    px.wall_amplitude = static_cast<float>(w_sum / n_rays);
    px.wall_range = static_cast<float>(wr_sum / w_sum);
  }
  return px;
}

// The per-pixel truth of one view: the dominant label, the bias and the wall's share.
void fill_pixel_truth(const std::vector<PixelReturn>& returns, TofPixelTruth* t) {
  const std::size_t pixels = returns.size();
  t->label.assign(pixels, 0);
  t->bias_m.assign(pixels, 0.f);
  t->background_share.assign(pixels, 0.f);
  for (std::size_t p = 0; p < pixels; ++p) {
    const PixelReturn& px = returns[p];
    const float total = px.person_amplitude + px.wall_amplitude;
    if (total <= 0) continue;
    t->background_share[p] = px.wall_amplitude / total;
    if (px.person_amplitude >= px.wall_amplitude) t->label[p] = px.label;
    if (px.person_amplitude > 0) t->bias_m[p] = px.bias;
  }
}

// The person's sway in frame f of view k (none in frame 0), about the turning axis.
void frame_sway(const TofSimOptions& o, int k, int f, Eigen::Matrix3f* sway_r, Vec3* sway_t) {
  *sway_r = Eigen::Matrix3f::Identity();
  *sway_t = Vec3::Zero();
  if (f == 0) return;
  synthetic::Rng rng(o.seed, kJitterStream + (static_cast<std::uint64_t>(k) << 24) +
                                 static_cast<std::uint64_t>(f));
  const auto [g0, g1] = gaussian_pair(rng);
  const auto [g2, g3] = gaussian_pair(rng);
  const auto [g4, g5] = gaussian_pair(rng);
  const Vec3d axis = Vec3d(g0, g1, g2).normalized();
  *sway_r = Eigen::AngleAxisd(o.jitter_rotation * g3, axis).toRotationMatrix().cast<float>();
  *sway_t = Vec3(static_cast<float>(o.jitter_translation * g4),
                 static_cast<float>(o.jitter_translation * g5),
                 static_cast<float>(o.jitter_translation * gaussian_pair(rng).first));
}

// One frame's depth and amplitude of a pixel with a return: the person's range moved with the
// sway, person and wall added as phasors of the modulation, then range and amplitude noise
// (g_depth, g_amp) by the sensor's model; depth 0 where too dim or not in front.
void measure_pixel(const TofSetup& c, const PixelReturn& px, const Vec3& ray, int f,
                   const Eigen::Matrix3f& sway_r, const Vec3& sway_t, double g_depth, double g_amp,
                   float* depth, float* amplitude_out) {
  const TofSimOptions& o = c.o;
  double range = 0, amplitude = 0;
  float person_range = px.person_range;
  if (px.person_amplitude > 0 && f > 0) {
    // The swayed tangent plane crossed by the pixel's ray, against the still one.
    const Vec3 n1 = sway_r * px.normal;
    const Vec3 p1 = c.pivot_camera + sway_r * (px.point - c.pivot_camera) + sway_t;
    const float c0 = px.normal.dot(ray), c1 = n1.dot(ray);
    if (std::abs(c0) > 0.05f && std::abs(c1) > 0.05f) {
      const float t0 = px.normal.dot(px.point) / c0, t1 = n1.dot(p1) / c1;
      person_range += std::clamp(t1 - t0, -0.02f, 0.02f);
    }
  }
  if (px.person_amplitude > 0 && px.wall_amplitude > 0) {
    const std::complex<double> sum =
        std::polar(static_cast<double>(px.person_amplitude), c.phase_per_metre * person_range) +
        std::polar(static_cast<double>(px.wall_amplitude), c.phase_per_metre * px.wall_range);
    amplitude = std::abs(sum);
    double phase = std::arg(sum);
    if (phase < 0) phase += kTwoPi;
    range = phase / c.phase_per_metre;
  } else if (px.person_amplitude > 0) {
    amplitude = px.person_amplitude;
    range = person_range;
  } else {
    amplitude = px.wall_amplitude;
    range = px.wall_range;
  }
  const double hair =
      px.hair_share * px.person_amplitude / (px.person_amplitude + px.wall_amplitude);
  const double rel = range / o.reference_distance;
  const double sigma =
      o.depth_noise * rel * rel *
      std::sqrt(c.reference_amplitude / std::max<double>(amplitude, o.min_amplitude));
  const double sigma_hair = hair * o.hair_temporal_noise;
  const double noisy_range = range + std::sqrt(sigma * sigma + sigma_hair * sigma_hair) * g_depth;
  const double noisy_amplitude = std::clamp(amplitude + o.amplitude_noise * g_amp, 0.0, 1.0);
  *amplitude_out = static_cast<float>(noisy_amplitude);
  if (noisy_amplitude >= o.min_amplitude && noisy_range > 0)
    *depth = static_cast<float>(noisy_range * ray.z());
}

// Frame f of view k from the view's returns: each row draws its noise from a stream of its own.
void simulate_frame(const TofSetup& c, const std::vector<PixelReturn>& returns,
                    const std::vector<Vec3>& centre_ray, int k, int f, TofFrame* frame) {
  const TofSimOptions& o = c.o;
  Eigen::Matrix3f sway_r;
  Vec3 sway_t;
  frame_sway(o, k, f, &sway_r, &sway_t);
  frame->depth_m.assign(c.pixels, 0.f);
  frame->amplitude.assign(c.pixels, 0.f);
  tbb::parallel_for(tbb::blocked_range<int>(0, c.H), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      synthetic::Rng rng(o.seed, kNoiseStream + (static_cast<std::uint64_t>(k) << 40) +
                                     (static_cast<std::uint64_t>(f) << 16) +
                                     static_cast<std::uint64_t>(v));
      for (int u = 0; u < c.W; ++u) {
        const std::size_t p = static_cast<std::size_t>(v) * c.W + u;
        const PixelReturn& px = returns[p];
        const auto [g_depth, g_amp] = gaussian_pair(rng);
        if (px.person_amplitude <= 0 && px.wall_amplitude <= 0) continue;
        measure_pixel(c, px, centre_ray[p], f, sway_r, sway_t, g_depth, g_amp, &frame->depth_m[p],
                      &frame->amplitude[p]);
      }
    }
  });
}

}  // namespace

TofCapture simulate_tof_capture(const TofScene& scene, const TofSimOptions& o,
                                std::vector<TofPixelTruth>* pixel_truth) {
  validate(o);
  require(scene.head.mesh.n_faces() > 0 && scene.surface && scene.surface->mesh.n_faces() > 0,
          "the scene has no faces");
  const TofSetup c = tof_setup(scene.head, o);
  const int W = c.W, H = c.H;
  const TofIntrinsics& K = c.K;

  TofCapture capture;
  TofTruth truth;
  truth.surface = *scene.surface;
  capture.views.resize(static_cast<std::size_t>(o.views));
  if (pixel_truth) pixel_truth->assign(static_cast<std::size_t>(o.views), {});

  // The unit viewing ray of each pixel centre, and its z (depth = range * z).
  std::vector<Vec3> centre_ray(c.pixels);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      centre_ray[static_cast<std::size_t>(v) * W + u] =
          Vec3(static_cast<float>((u + 0.5 - K.cx) / K.fx),
               static_cast<float>((v + 0.5 - K.cy) / K.fy), 1.0f)
              .normalized();

  for (int k = 0; k < o.views; ++k) {
    const Eigen::Isometry3d world_to_camera = c.camera * rotation_y_about(c.pivot, k * o.turn_step);
    truth.world_to_camera.push_back(world_to_camera);
    const std::unique_ptr<ViewScene> vs = view_scene(scene, o, k, world_to_camera);
    std::vector<PixelReturn> returns(c.pixels);
    tbb::parallel_for(tbb::blocked_range<int>(0, H), [&](const tbb::blocked_range<int>& rows) {
      for (int v = rows.begin(); v < rows.end(); ++v)
        for (int u = 0; u < W; ++u)
          returns[static_cast<std::size_t>(v) * W + u] = cast_pixel(c, *vs, u, v);
    });
    if (pixel_truth) fill_pixel_truth(returns, &(*pixel_truth)[static_cast<std::size_t>(k)]);

    TofView& view = capture.views[static_cast<std::size_t>(k)];
    char name[32];
    std::snprintf(name, sizeof name, "view_%02d", k);
    view.name = name;
    view.intrinsics = K;
    view.frames.resize(static_cast<std::size_t>(o.frames));
    for (int f = 0; f < o.frames; ++f)
      simulate_frame(c, returns, centre_ray, k, f, &view.frames[static_cast<std::size_t>(f)]);
  }
  capture.truth = std::move(truth);
  return capture;
}

}  // namespace ss::scan
