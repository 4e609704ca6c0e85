#include "core/scan/depth_mesh.hpp"
#include "core/scan/temporal_average.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "core/scan_synthetic.hpp"

namespace {

using ss::scan::TofView;
using ss::scan::ViewMesh;

TofView noisy_plane(int frames, float sigma, unsigned seed) {
  TofView view;
  view.name = "plane";
  view.intrinsics = ss::test::sr4000();
  std::mt19937 rng(seed);
  std::normal_distribution<float> g(0.0f, sigma);
  const std::size_t n = std::size_t(view.intrinsics.width) * view.intrinsics.height;
  for (int f = 0; f < frames; ++f) {
    ss::scan::TofFrame frame;
    frame.depth_m.resize(n);
    frame.amplitude.assign(n, 0.6f);
    for (std::size_t i = 0; i < n; ++i) frame.depth_m[i] = 1.0f + g(rng);
    view.frames.push_back(std::move(frame));
  }
  return view;
}

double depth_rms(const ViewMesh& m, float truth) {
  double s = 0;
  for (const auto& p : m.points) s += std::pow(p.z() - truth, 2);
  return std::sqrt(s / double(m.size()));
}

TEST(TemporalAverage, NoiseFallsWithSquareRootOfFrames) {
  const float sigma = 0.005f;
  for (int frames : {16, 100}) {
    const TofView view = noisy_plane(frames, sigma, 11);
    const ViewMesh m = ss::scan::average_view_mesh(view);
    ASSERT_GT(m.size(), 20000u);
    const double expected = sigma / std::sqrt(double(frames));
    const double rms = depth_rms(m, 1.0f);
    // Trimming at 3 sigma costs under 2 % of efficiency; allow sampling spread around it.
    EXPECT_GT(rms, 0.85 * expected) << frames;
    EXPECT_LT(rms, 1.2 * expected) << frames;
    double mean_var = 0;
    for (float v : m.depth_variance) mean_var += v;
    mean_var /= double(m.size());
    EXPECT_NEAR(std::sqrt(mean_var), sigma, 0.1 * sigma);
    for (float a : m.amplitude) EXPECT_NEAR(a, 0.6f, 1e-5f);
  }
}

TEST(TemporalAverage, FlyingAndRarelyValidPixelsGoAway) {
  const auto k = ss::test::sr4000();
  const ss::test::SyntheticBody body = ss::test::default_body();
  const ss::test::ViewTruth truth = ss::test::render_truth(body, k, 0.3);
  TofView view = ss::test::make_view(truth, k, 60, 5);
  // A patch of wall pixels that return a foreground depth in only 20 % of the frames.
  for (std::size_t f = 0; f < view.frames.size(); f += 5)
    for (int v = 5; v < 15; ++v)
      for (int u = 5; u < 15; ++u) view.frames[f].depth_m[v * k.width + u] = 1.5f;

  // A single frame keeps flying pixels: vertices far from the true surface.
  const ViewMesh frame = ss::scan::depth_mesh(k, view.frames[0]);
  int frame_far = 0;
  for (std::size_t i = 0; i < frame.size(); ++i)
    frame_far += std::abs(frame.points[i].z() - truth.depth[frame.pixel[i]]) > 0.1f;
  EXPECT_GT(frame_far, 5);

  const ViewMesh avg = ss::scan::average_view_mesh(view);
  ASSERT_GT(avg.size(), 3000u);
  for (std::size_t i = 0; i < avg.size(); ++i) {
    const int p = avg.pixel[i];
    ASSERT_TRUE(truth.body[p]) << "vertex on a non-body pixel " << p;
    const float tol = truth.hair[p] ? 0.02f : 0.006f;
    EXPECT_LT(std::abs(avg.points[i].z() - truth.depth[p]), tol) << "pixel " << p;
  }
}

TEST(TemporalAverage, ViewWithoutForegroundIsAnError) {
  TofView view = noisy_plane(5, 0.001f, 1);
  view.name = "view_07";
  for (auto& f : view.frames)
    for (auto& z : f.depth_m) z = 3.0f;  // all beyond max_depth
  try {
    ss::scan::average_view_mesh(view);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("view_07"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no foreground"), std::string::npos) << e.what();
  }
}

TEST(TemporalAverage, InconsistentFramesAreAnError) {
  TofView view = noisy_plane(4, 0.001f, 1);
  view.name = "view_03";
  view.frames[2].amplitude.pop_back();
  try {
    ss::scan::average_view_mesh(view);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("view_03"), std::string::npos) << what;
    EXPECT_NE(what.find("frame 2"), std::string::npos) << what;
  }
  view.frames.clear();
  EXPECT_THROW(ss::scan::average_view_mesh(view), std::invalid_argument);
  TofView bad = noisy_plane(2, 0.001f, 1);
  bad.intrinsics.width = -3;
  EXPECT_THROW(ss::scan::average_view_mesh(bad), std::invalid_argument);
}

TEST(TemporalAverage, EightViewsOfHundredFramesAreFast) {
  const auto k = ss::test::sr4000();
  const ss::test::SyntheticBody body = ss::test::default_body();
  const ss::test::ViewTruth truth = ss::test::render_truth(body, k, 0.0);
  const TofView view = ss::test::make_view(truth, k, 100, 2);
  const auto start = std::chrono::steady_clock::now();
  std::size_t vertices = 0;
  for (int r = 0; r < 8; ++r) vertices += ss::scan::average_view_mesh(view).size();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  RecordProperty("seconds_8x100", std::to_string(seconds));
  std::printf("8 views x 100 frames averaged in %.3f s (%zu vertices)\n", seconds, vertices);
  EXPECT_GT(vertices, 8u * 3000u);
  // The budget is 0.5 s on two idle cores; the bound leaves room for a loaded test machine.
  EXPECT_LT(seconds, 2.0);
}

}  // namespace
