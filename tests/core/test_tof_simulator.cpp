// Tests of the TOF simulator: intrinsics and field of view, determinism per seed (and for any
// thread count), the measured depth noise on skin, hair's larger temporal variance, bias and
// lower amplitude, flying pixels at depth edges, the per-view deformation and the truth poses.
#include "core/scan/tof_simulator.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace ss::scan {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Small and fast: fewer strands (the hair surface is still closed and labelled) and views.
TofSimOptions small_options() {
  TofSimOptions o;
  o.views = 2;
  o.frames = 5;
  o.strands = 1000;
  return o;
}

// One view, one frame, without noise, bias or sway.
TofSimOptions noiseless_single_frame() {
  TofSimOptions o = small_options();
  o.views = 1;
  o.frames = 1;
  o.depth_noise = o.body_bias_max = o.hair_bias_min = o.hair_bias_max = 0;
  o.hair_temporal_noise = o.amplitude_noise = 0;
  o.jitter_rotation = o.jitter_translation = 0;
  return o;
}

// The scene of small_options(), built once for the tests that vary only the camera and noise.
const TofScene& scene() {
  static const TofScene s = make_tof_scene(small_options());
  return s;
}

struct Simulated {
  TofCapture capture;
  std::vector<TofPixelTruth> pixels;
};

// Two views of 30 frames, shared by the statistical tests.
const Simulated& burst() {
  static const Simulated s = [] {
    TofSimOptions o = small_options();
    o.frames = 30;
    Simulated r;
    r.capture = simulate_tof_capture(scene(), o, &r.pixels);
    return r;
  }();
  return s;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

bool is_hair(std::uint8_t label) {
  return label == static_cast<std::uint8_t>(RegionLabel::Hair);
}
bool is_skin(std::uint8_t label) {
  return label == static_cast<std::uint8_t>(RegionLabel::Body) ||
         label == static_cast<std::uint8_t>(RegionLabel::Face);
}

// Per-pixel temporal mean and standard deviation of depth over frames where it has a return;
// NaN unless every frame returned.
struct PixelStats {
  std::vector<double> mean, stddev;
};
PixelStats stats(const TofView& view) {
  const std::size_t n = view.frames.front().depth_m.size();
  PixelStats s;
  s.mean.assign(n, NAN);
  s.stddev.assign(n, NAN);
  for (std::size_t p = 0; p < n; ++p) {
    double sum = 0, sq = 0;
    bool all = true;
    for (const TofFrame& f : view.frames) {
      const double d = f.depth_m[p];
      all &= d > 0;
      sum += d;
    }
    if (!all) continue;
    const double m = sum / view.frames.size();
    for (const TofFrame& f : view.frames) sq += (f.depth_m[p] - m) * (f.depth_m[p] - m);
    s.mean[p] = m;
    s.stddev[p] = std::sqrt(sq / (view.frames.size() - 1));
  }
  return s;
}

TEST(TofSimulator, IntrinsicsAndFieldOfView) {
  const TofSimOptions o;
  const TofIntrinsics k = tof_intrinsics(o);
  EXPECT_EQ(k.width, 176);
  EXPECT_EQ(k.height, 144);
  EXPECT_NEAR(2 * std::atan(0.5 * k.width / k.fx), 43.6 * kDeg, 1e-4);
  EXPECT_NEAR(2 * std::atan(0.5 * k.height / k.fy), 34.6 * kDeg, 1e-4);
  EXPECT_NEAR(k.fx, 220.0, 0.5);
  EXPECT_DOUBLE_EQ(k.cx, 88.0);
  EXPECT_DOUBLE_EQ(k.cy, 72.0);

  const TofCapture& c = burst().capture;
  ASSERT_EQ(c.views.size(), 2u);
  for (const TofView& v : c.views) {
    EXPECT_EQ(v.intrinsics.fx, k.fx);
    EXPECT_EQ(v.intrinsics.cy, k.cy);
    ASSERT_EQ(v.frames.size(), 30u);
    for (const TofFrame& f : v.frames) {
      ASSERT_EQ(f.depth_m.size(), 176u * 144u);
      ASSERT_EQ(f.amplitude.size(), 176u * 144u);
      for (std::size_t p = 0; p < f.depth_m.size(); ++p) {
        ASSERT_TRUE(std::isfinite(f.depth_m[p]) && f.depth_m[p] >= 0) << p;
        ASSERT_TRUE(f.amplitude[p] >= 0 && f.amplitude[p] <= 1) << p;
      }
    }
  }
  EXPECT_EQ(c.views[0].name, "view_00");
  EXPECT_EQ(c.views[1].name, "view_01");
}

TEST(TofSimulator, DeterministicPerSeedAndThreadCount) {
  TofSimOptions o = small_options();
  o.views = 1;
  o.frames = 2;
  const TofCapture a = simulate_tof_capture(o);
  TofCapture b;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    b = simulate_tof_capture(o);
  }
  ASSERT_EQ(a.views.size(), b.views.size());
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(a.views[0].frames[f].depth_m, b.views[0].frames[f].depth_m);
    EXPECT_EQ(a.views[0].frames[f].amplitude, b.views[0].frames[f].amplitude);
  }
  // Frames of a view differ (noise), and another seed gives another scan.
  EXPECT_NE(a.views[0].frames[0].depth_m, a.views[0].frames[1].depth_m);
  // The scene-based overload gives the same frames.
  EXPECT_EQ(simulate_tof_capture(scene(), o).views[0].frames[1].depth_m,
            a.views[0].frames[1].depth_m);
  o.seed = 2;
  const TofCapture c = simulate_tof_capture(o);
  std::size_t differing = 0;
  for (std::size_t p = 0; p < c.views[0].frames[0].depth_m.size(); ++p)
    differing += c.views[0].frames[0].depth_m[p] != a.views[0].frames[0].depth_m[p];
  EXPECT_GT(differing, 5000u);
}

TEST(TofSimulator, SkinNoiseIsAboutFourMillimetresAtOnePointThreeMetres) {
  const Simulated& s = burst();
  const PixelStats st = stats(s.capture.views[0]);
  const TofPixelTruth& t = s.pixels[0];
  std::vector<double> sigma;
  for (std::size_t p = 0; p < st.mean.size(); ++p)
    if (is_skin(t.label[p]) && t.background_share[p] == 0 && std::isfinite(st.mean[p]) &&
        std::abs(st.mean[p] - 1.3) < 0.06)
      sigma.push_back(st.stddev[p]);
  ASSERT_GT(sigma.size(), 200u);
  const double m = median(sigma);
  EXPECT_GT(m, 0.003) << m;
  EXPECT_LT(m, 0.0055) << m;
}

TEST(TofSimulator, HairIsNoisierBiasedAndDarkerThanSkin) {
  const Simulated& s = burst();
  for (std::size_t v = 0; v < 2; ++v) {
    const TofView& view = s.capture.views[v];
    const PixelStats st = stats(view);
    const TofPixelTruth& t = s.pixels[v];
    std::vector<double> hair_sigma, skin_sigma, hair_bias, skin_bias, hair_amp, skin_amp;
    for (std::size_t p = 0; p < st.mean.size(); ++p) {
      if (t.background_share[p] != 0) continue;
      double amplitude = 0;
      for (const TofFrame& f : view.frames) amplitude += f.amplitude[p] / view.frames.size();
      if (is_hair(t.label[p])) {
        hair_bias.push_back(t.bias_m[p]);
        hair_amp.push_back(amplitude);
        if (std::isfinite(st.stddev[p])) hair_sigma.push_back(st.stddev[p]);
      } else if (is_skin(t.label[p])) {
        skin_bias.push_back(t.bias_m[p]);
        skin_amp.push_back(amplitude);
        if (std::isfinite(st.stddev[p])) skin_sigma.push_back(st.stddev[p]);
      }
    }
    ASSERT_GT(hair_sigma.size(), 300u) << v;
    ASSERT_GT(skin_sigma.size(), 1000u) << v;
    EXPECT_GT(median(hair_sigma), 2.0 * median(skin_sigma)) << v;
    EXPECT_GT(median(hair_bias), 0.005) << v;
    EXPECT_GT(median(hair_bias), 1.5 * median(skin_bias)) << v;
    EXPECT_LT(median(skin_bias), TofSimOptions{}.body_bias_max) << v;
    EXPECT_LT(median(hair_amp), 0.6 * median(skin_amp)) << v;
  }
}

TEST(TofSimulator, MeasuredBiasIsLargerInHair) {
  // The same scan without noise, bias or sway: the difference of the noisy scan's temporal mean
  // is the bias the pipeline has to live with.
  const TofSimOptions clean = noiseless_single_frame();
  const TofCapture c = simulate_tof_capture(scene(), clean);
  const Simulated& s = burst();
  const PixelStats st = stats(s.capture.views[0]);
  const TofPixelTruth& t = s.pixels[0];
  std::vector<double> hair, skin;
  for (std::size_t p = 0; p < st.mean.size(); ++p) {
    const double truth = c.views[0].frames[0].depth_m[p];
    if (t.background_share[p] != 0 || !std::isfinite(st.mean[p]) || truth <= 0) continue;
    if (is_hair(t.label[p])) hair.push_back(st.mean[p] - truth);
    if (is_skin(t.label[p])) skin.push_back(st.mean[p] - truth);
  }
  ASSERT_GT(hair.size(), 300u);
  EXPECT_GT(median(hair), 0.006);
  EXPECT_LT(median(hair), 0.03);
  EXPECT_GT(median(hair), 1.5 * median(skin));
  EXPECT_LT(std::abs(median(skin)), TofSimOptions{}.body_bias_max);
}

TEST(TofSimulator, HeadTurnMovesTheHeadAndHairNotTheChest) {
  TofSimOptions clean = noiseless_single_frame();
  clean.deformation = 0;
  const TofCapture still = simulate_tof_capture(scene(), clean);
  clean.head_turn = 0.2f;
  const TofCapture turned = simulate_tof_capture(scene(), clean);
  const std::vector<float>& a = still.views[0].frames[0].depth_m;
  const std::vector<float>& b = turned.views[0].frames[0].depth_m;
  const int W = clean.width, H = clean.height;
  std::size_t head_moved = 0, chest = 0, chest_moved = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t p = static_cast<std::size_t>(v) * W + u;
      if (!(a[p] > 0 && a[p] < 2 && b[p] > 0 && b[p] < 2)) continue;
      const bool moved = std::abs(a[p] - b[p]) > 0.003f;
      if (v < H / 3) head_moved += moved;  // above the chin
      if (v > 3 * H / 4) {                 // the chest, below the neck
        ++chest;
        chest_moved += std::abs(a[p] - b[p]) > 1e-4f;
      }
    }
  EXPECT_GT(head_moved, 300u);
  ASSERT_GT(chest, 1000u);
  EXPECT_LT(chest_moved, chest / 100);  // silhouette pixels only
  clean.head_turn = 0.5f;
  EXPECT_THROW(simulate_tof_capture(scene(), clean), std::invalid_argument);
}

TEST(TofSimulator, FlyingPixelsAtDepthEdges) {
  const Simulated& s = burst();
  const TofFrame& f = s.capture.views[0].frames[0];
  const TofPixelTruth& t = s.pixels[0];
  // Nothing stands between the person (within ~1.7 m) and the wall at 3 m: depths there are
  // mixed returns of pixels straddling the silhouette.
  std::size_t flying = 0, mixed = 0;
  for (std::size_t p = 0; p < f.depth_m.size(); ++p) {
    if (f.depth_m[p] > 1.8f && f.depth_m[p] < 2.6f) {
      ++flying;
      mixed += t.background_share[p] > 0 && t.background_share[p] < 1;
    }
  }
  EXPECT_GT(flying, 30u);
  EXPECT_GE(mixed, flying * 95 / 100);
  // The wall is there too.
  std::size_t wall = 0;
  for (std::size_t p = 0; p < f.depth_m.size(); ++p)
    wall += t.background_share[p] == 1 && std::abs(f.depth_m[p] - 3.0f) < 0.3f;
  EXPECT_GT(wall, 5000u);
}

TEST(TofSimulator, TruthPosesTurnFortyFiveDegreesAboutTheVertical) {
  TofSimOptions o = small_options();
  o.views = 8;
  o.frames = 1;
  o.supersampling = 1;
  const TofCapture c = simulate_tof_capture(scene(), o);
  ASSERT_TRUE(c.truth.has_value());
  ASSERT_EQ(c.truth->world_to_camera.size(), 8u);
  EXPECT_GT(c.truth->surface.count_label(RegionLabel::Hair), 1000u);
  EXPECT_GT(c.truth->surface.count_label(RegionLabel::Body), 1000u);
  for (std::size_t k = 0; k + 1 < 8; ++k) {
    // camera_k = W_k x; the person's motion between views seen in camera coordinates.
    const Eigen::Isometry3d step =
        c.truth->world_to_camera[k + 1] * c.truth->world_to_camera[k].inverse();
    const Eigen::AngleAxisd aa(step.rotation());
    EXPECT_NEAR(aa.angle(), 45 * kDeg, 1e-9) << k;
    EXPECT_GT(std::abs(aa.axis().y()), 1 - 1e-9) << k;  // camera y is the vertical
  }
  // The camera stands about 1.3 m from the turning axis; the first view sees the face.
  const Eigen::Vector3d eye = c.truth->world_to_camera[0].inverse().translation();
  EXPECT_NEAR(std::hypot(eye.x(), eye.z()), 1.3, 0.1);
  EXPECT_GT(eye.z(), 1.0);
  // The eight views see different sides: the mean depth of the person changes.
  EXPECT_NE(c.views[0].frames[0].depth_m, c.views[4].frames[0].depth_m);
}

TEST(TofSimulator, DeformationIsSmallAndLowFrequency) {
  TofSimOptions o = small_options();
  o.views = 2;
  o.frames = 1;
  o.depth_noise = o.body_bias_max = o.hair_bias_min = o.hair_bias_max = 0;
  o.hair_temporal_noise = o.amplitude_noise = 0;
  const TofCapture deformed = simulate_tof_capture(scene(), o);
  o.deformation = 0;
  std::vector<TofPixelTruth> t;
  const TofCapture rigid = simulate_tof_capture(scene(), o, &t);
  for (std::size_t v = 0; v < 2; ++v) {
    std::vector<double> diff;
    for (std::size_t p = 0; p < t[v].label.size(); ++p) {
      const float a = deformed.views[v].frames[0].depth_m[p];
      const float b = rigid.views[v].frames[0].depth_m[p];
      if (t[v].background_share[p] == 0 && is_skin(t[v].label[p]) && a > 0 && b > 0)
        diff.push_back(std::abs(a - b));
    }
    ASSERT_GT(diff.size(), 1000u);
    const double typical = median(diff);
    EXPECT_GT(typical, 0.0005) << v;
    EXPECT_LT(typical, 0.01) << v;
  }
}

TEST(TofSimulator, RejectsBadOptions) {
  const auto bad = [](auto edit) {
    TofSimOptions o = small_options();
    edit(o);
    EXPECT_THROW(simulate_tof_capture(o), std::invalid_argument);
  };
  bad([](TofSimOptions& o) { o.views = 0; });
  bad([](TofSimOptions& o) { o.frames = 0; });
  bad([](TofSimOptions& o) { o.width = 0; });
  bad([](TofSimOptions& o) { o.hfov = NAN; });
  bad([](TofSimOptions& o) { o.vfov = M_PI; });
  bad([](TofSimOptions& o) { o.camera_distance = -1; });
  bad([](TofSimOptions& o) { o.depth_noise = -0.001f; });
  bad([](TofSimOptions& o) { o.hair_bias_min = 0.05f; });
  bad([](TofSimOptions& o) { o.background_distance = 1.0f; });
  bad([](TofSimOptions& o) { o.supersampling = 0; });
  EXPECT_THROW(simulate_tof_capture(TofScene{}, small_options()), std::invalid_argument);
}

}  // namespace
}  // namespace ss::scan
