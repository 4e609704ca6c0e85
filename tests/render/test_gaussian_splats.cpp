// Strands as Gaussians: the CPU maths (eq. 5 covariance, EWA projection, 2D Mip filter, depth
// order) and the splats drawn through the GL engine on the OSMesa context, including the
// zoom-out coverage that the Mip filter (eq. 9) is there to keep.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "core/io/png_image.hpp"
#include "render/engine.hpp"
#include "render/gaussian_splats.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "render/strand_geometry.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

constexpr float kR = 5e-4f;

// ---------------------------------------------------------------- CPU maths

TEST(GaussianMath, SegmentCovarianceHasHalfLengthAlongAndRadiusAcross) {
  const Eigen::Vector3f p0(0.1f, 0.2f, -0.05f), p1(0.103f, 0.198f, -0.049f);
  const Eigen::Vector3f d = (p1 - p0).normalized();
  const float half = 0.5f * (p1 - p0).norm();
  const Eigen::Matrix3f s = segment_covariance(p0, p1, kR);
  EXPECT_LT((s - s.transpose()).norm(), 1e-12f);
  EXPECT_NEAR((s * d - half * half * d).norm() / (half * half), 0.f, 1e-4f);
  const Eigen::Vector3f n = d.unitOrthogonal(), m = d.cross(n);
  EXPECT_NEAR((s * n - kR * kR * n).norm() / (kR * kR), 0.f, 1e-3f);
  EXPECT_NEAR((s * m - kR * kR * m).norm() / (kR * kR), 0.f, 1e-3f);
  // The same as R S Sᵀ Rᵀ with R taking x onto the segment.
  const Eigen::Quaternionf q = x_axis_rotation(p1 - p0);
  EXPECT_NEAR((q * Eigen::Vector3f::UnitX() - d).norm(), 0.f, 1e-6f);
  EXPECT_LT((gaussian_covariance(q, {half, kR, kR}) - s).norm(), 1e-6f * half * half);
}

TEST(GaussianMath, RotationOfDegenerateAndOppositeDirections) {
  const Eigen::Quaternionf back = x_axis_rotation({-2.f, 0.f, 0.f});
  EXPECT_NEAR((back * Eigen::Vector3f::UnitX() - Eigen::Vector3f(-1, 0, 0)).norm(), 0.f, 1e-6f);
  EXPECT_TRUE(x_axis_rotation(Eigen::Vector3f::Zero()).isApprox(Eigen::Quaternionf::Identity()));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(x_axis_rotation({nan, 0.f, 1.f}).isApprox(Eigen::Quaternionf::Identity()));
}

// Central differences of ViewCamera::project, an independent path through the same matrices.
Eigen::Matrix<float, 2, 3> finite_difference_jacobian(const ViewCamera& camera,
                                                      const Eigen::Vector3f& x, float h) {
  Eigen::Matrix<float, 2, 3> j;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3f a = x, b = x;
    a[k] -= h;
    b[k] += h;
    j.col(k) = (camera.project(b) - camera.project(a)).head<2>() / (2.f * h);
  }
  return j;
}

TEST(GaussianMath, ProjectedCovarianceMatchesAFiniteDifferenceJacobian) {
  OrbitCamera orbit;
  orbit.target = {0.02f, 1.6f, 0.01f};
  orbit.distance = 0.6f;
  orbit.azimuth = 0.7f;
  orbit.elevation = 0.3f;
  Camera rig_camera;  // a principal point well off centre exercises the general Jacobian
  rig_camera.width = 640;
  rig_camera.height = 480;
  rig_camera.fx = 700;
  rig_camera.fy = 690;
  rig_camera.cx = 250;
  rig_camera.cy = 300;
  rig_camera.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
  rig_camera.translation = {0.0, -1.6, 0.7};
  for (const ViewCamera& camera :
       {orbit.view(800, 600), view_from_camera(rig_camera, 640, 480, 0.05f, 10.f)}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.08f, 0.08f);
    const Eigen::Vector3f centre =
        camera.view.inverse().topRightCorner<3, 1>() +
        camera.view.inverse().topLeftCorner<3, 3>() * Eigen::Vector3f(0.f, 0.f, -0.6f);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Vector3f x = centre + Eigen::Vector3f(u(rng), u(rng), u(rng));
      const Eigen::Matrix<float, 2, 3> j = pixel_jacobian(camera, x);
      const Eigen::Matrix<float, 2, 3> fd = finite_difference_jacobian(camera, x, 2e-3f);
      EXPECT_LT((j - fd).norm(), 2e-3f * j.norm()) << "trial " << trial;
      const Eigen::Vector3f p1 = x + Eigen::Vector3f(u(rng), u(rng), u(rng)) * 0.03f;
      const Eigen::Matrix3f s = segment_covariance(x, p1, kR);
      const Eigen::Matrix2f sigma = project_covariance(camera, x, s);
      const Eigen::Matrix2f expected = fd * s * fd.transpose();
      EXPECT_LT((sigma - expected).norm(), 5e-3f * expected.norm()) << "trial " << trial;
      EXPECT_GT(sigma.determinant(), 0.f);
    }
  }
  // Behind the camera there is no projection.
  const ViewCamera camera = orbit.view(800, 600);
  EXPECT_EQ(pixel_jacobian(camera, camera.eye + (camera.eye - orbit.target)).norm(), 0.f);
}

TEST(GaussianMath, MipFilterHasTheAnalyticOpacityFactor) {
  const Eigen::Matrix2f thin = Eigen::Vector2f(0.01f, 4.f).asDiagonal();
  const MipFiltered f = mip_filter(thin, 0.1f);
  EXPECT_NEAR(f.opacity_scale, std::sqrt(0.01f * 4.f / (0.11f * 4.1f)), 1e-6f);  // 0.2978
  EXPECT_NEAR(f.covariance(0, 0), 0.11f, 1e-7f);
  EXPECT_NEAR(f.covariance(1, 1), 4.1f, 1e-6f);
  EXPECT_NEAR(f.covariance(0, 1), 0.f, 1e-7f);
  // A rotated Gaussian gets the same factor (s·I is isotropic).
  const Eigen::Matrix2f r = Eigen::Rotation2Df(0.6f).toRotationMatrix();
  EXPECT_NEAR(mip_filter(r * thin * r.transpose(), 0.1f).opacity_scale, f.opacity_scale, 1e-5f);
  // The splat's integral opacity · 2π sqrt(det Σ) is kept.
  EXPECT_NEAR(f.opacity_scale * std::sqrt(f.covariance.determinant()),
              std::sqrt(thin.determinant()), 1e-6f);
  // Large Gaussians are barely touched; s = 0 is the identity; a line (det 0) gets 0.
  EXPECT_NEAR(mip_filter(Eigen::Matrix2f::Identity() * 100.f, 0.1f).opacity_scale, 0.999f, 1e-4f);
  EXPECT_EQ(mip_filter(thin, 0.f).opacity_scale, 1.f);
  EXPECT_EQ(mip_filter(thin, 0.f).covariance, thin);
  EXPECT_EQ(mip_filter(Eigen::Vector2f(0.f, 4.f).asDiagonal(), 0.1f).opacity_scale, 0.f);
}

TEST(GaussianMath, SemiAxesAndAlphaOfA2DGaussian) {
  const Eigen::Matrix2f r = Eigen::Rotation2Df(-1.1f).toRotationMatrix();
  const Eigen::Matrix2f sigma = r * Eigen::Vector2f(9.f, 0.25f).asDiagonal() * r.transpose();
  const Eigen::Matrix2f axes = splat_semi_axes(sigma);
  EXPECT_LT((axes * axes.transpose() - sigma).norm(), 1e-4f);
  EXPECT_NEAR(axes.col(0).norm(), 3.f, 1e-5f);
  EXPECT_NEAR(axes.col(1).norm(), 0.5f, 1e-5f);
  EXPECT_NEAR(axes.col(0).dot(axes.col(1)), 0.f, 1e-5f);
  EXPECT_NEAR(splat_alpha(sigma, 0.8f, axes.col(0)), 0.8f * std::exp(-0.5f), 1e-5f);
  EXPECT_NEAR(splat_alpha(sigma, 0.8f, 2.f * axes.col(1)), 0.8f * std::exp(-2.f), 1e-5f);
  EXPECT_EQ(splat_alpha(Eigen::Matrix2f::Zero(), 1.f, {0.f, 0.f}), 0.f);
  // A diagonal covariance takes the coordinate axes.
  const Eigen::Matrix2f diag = splat_semi_axes(Eigen::Vector2f(1.f, 4.f).asDiagonal());
  EXPECT_NEAR(std::abs(diag(1, 0)), 2.f, 1e-6f);
  EXPECT_NEAR(std::abs(diag(0, 1)), 1.f, 1e-6f);
}

TEST(GaussianMath, BackToFrontOrderIsAStableDescendingSort) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> level(-50, 50);
  std::vector<float> depths(20000);
  for (float& d : depths) d = 0.01f * static_cast<float>(level(rng));  // many ties, both signs
  depths[5] = -0.f;
  depths[6] = 0.f;
  depths[7] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<std::uint32_t> order = back_to_front_order(depths);
  std::vector<std::uint32_t> expected(depths.size());
  std::iota(expected.begin(), expected.end(), 0u);
  auto key = [&](std::uint32_t i) {
    return std::isnan(depths[i]) ? std::numeric_limits<float>::infinity() : depths[i];
  };
  std::stable_sort(expected.begin(), expected.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return key(a) > key(b); });
  EXPECT_EQ(order, expected);
  EXPECT_EQ(order.front(), 7u);  // NaN first (farthest)
  EXPECT_TRUE(back_to_front_order({}).empty());
  EXPECT_EQ(back_to_front_order({1.f, 1.f, 1.f}), (std::vector<std::uint32_t>{0, 1, 2}));
}

TEST(GaussianMath, ViewDepthsAreDistancesInFrontOfTheCamera) {
  PointMatrix centres(3, 3);
  centres << 0, 0, 0, 0, 0, -1, 0.5f, 0.2f, 0.5f;
  const Eigen::Matrix4f view = look_at({0, 0, 2}, {0, 0, 0}, {0, 1, 0});
  const std::vector<float> d = view_depths(centres, 5, view);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_NEAR(d[0], 2.f, 1e-6f);
  EXPECT_NEAR(d[1], 3.f, 1e-6f);
  EXPECT_NEAR(d[2], 1.5f, 1e-6f);
  EXPECT_EQ(back_to_front_order(d), (std::vector<std::uint32_t>{1, 0, 2}));
}

TEST(GaussianMath, OneGaussianPerUsableSegment) {
  StrandSetData s = StrandSetData::from_polylines({
      {{0, 0, 0}, {0, -0.01f, 0}, {0, -0.01f, 0}, {0.01f, -0.01f, 0}},  // one zero-length segment
      {{1, 0, 0}},                                                      // a single point
      {{2, 0, 0}, {2, 0.02f, 0}},
  });
  s.colors = PointMatrix::Zero(static_cast<Eigen::Index>(s.point_count()), 3);
  s.colors.row(0) << 1, 0, 0;
  s.colors.row(1) << 0, 1, 0;
  const StrandGaussians g = strand_gaussians(s, kR, {0.3f, 0.3f, 0.3f});
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g.strands, (std::vector<std::uint32_t>{0, 0, 2}));
  EXPECT_EQ(g.strand_prefix, (std::vector<std::uint32_t>{0, 2, 2, 3}));
  EXPECT_TRUE(g.centres.row(0).isApprox(Eigen::RowVector3f(0, -0.005f, 0)));
  EXPECT_TRUE(g.scales.row(0).isApprox(Eigen::RowVector3f(0.005f, kR, kR)));
  EXPECT_TRUE(g.scales.row(1).isApprox(Eigen::RowVector3f(0.005f, kR, kR)));
  EXPECT_TRUE(g.half_axis(1).isApprox(Eigen::Vector3f(0.005f, 0, 0)));
  EXPECT_TRUE(g.half_axis(2).isApprox(Eigen::Vector3f(0, 0.01f, 0)));
  EXPECT_TRUE(g.covariance(2).isApprox(segment_covariance({2, 0, 0}, {2, 0.02f, 0}, kR)));
  EXPECT_EQ(g.opacities, Eigen::VectorXf::Ones(3));
  EXPECT_TRUE(g.has_colours);
  EXPECT_TRUE(g.colours.row(0).isApprox(Eigen::RowVector3f(0.5f, 0.5f, 0)));
  EXPECT_NEAR(g.params(0), 0.5f / 3.f, 1e-6f);
  EXPECT_NEAR(g.params(1), 2.5f / 3.f, 1e-6f);
  EXPECT_NEAR(g.params(2), 0.5f, 1e-6f);
  // Level of detail in whole strands of the order taken.
  EXPECT_EQ(g.count_for(1.f), 3u);
  EXPECT_EQ(g.count_for(0.34f), 2u);
  EXPECT_EQ(g.count_for(0.f), 2u);  // at least one strand
  const StrandGaussians reordered = strand_gaussians(s, kR, {0.3f, 0.3f, 0.3f}, {2, 0});
  EXPECT_EQ(reordered.strands, (std::vector<std::uint32_t>{2, 0, 0}));
  s.colors.resize(0, 3);
  const StrandGaussians plain = strand_gaussians(s, kR, {0.3f, 0.2f, 0.1f});
  EXPECT_FALSE(plain.has_colours);
  EXPECT_TRUE(plain.colours.row(1).isApprox(Eigen::RowVector3f(0.3f, 0.2f, 0.1f)));
  // A non-finite point drops the two segments touching it.
  s.positions(1, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(strand_gaussians(s, kR, {0, 0, 0}).size(), 2u);
}

TEST(GaussianMath, BadInputIsRejectedWithAReason) {
  StrandSetData s = StrandSetData::from_polylines({{{0, 0, 0}, {0, 1, 0}}});
  auto message = [&](const StrandSetData& set, float r, std::vector<std::uint32_t> order = {}) {
    try {
      strand_gaussians(set, r, {0, 0, 0}, order);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(s, 0.f).find("radius"), std::string::npos);
  EXPECT_NE(message(s, std::numeric_limits<float>::quiet_NaN()).find("radius"), std::string::npos);
  EXPECT_NE(message(s, kR, {3}).find("strand 3"), std::string::npos);
  StrandSetData wrong_colours = s;
  wrong_colours.colors = PointMatrix::Zero(5, 3);
  EXPECT_NE(message(wrong_colours, kR).find("colours"), std::string::npos);
  StrandSetData wrong_offsets = s;
  wrong_offsets.offsets = {0, 7};
  EXPECT_NE(message(wrong_offsets, kR).find("offsets"), std::string::npos);
  EXPECT_TRUE(message(s, kR).empty());
}

TEST(GaussianMath, StyleNameRoundTrips) {
  StrandStyle style = StrandStyle::Lines;
  ASSERT_TRUE(parse_strand_style("gaussians", &style));
  EXPECT_EQ(style, StrandStyle::Gaussians);
  EXPECT_STREQ(strand_style_name(StrandStyle::Gaussians), "gaussians");
  EXPECT_FALSE(parse_strand_style("splats", &style));
}

// ---------------------------------------------------------------- rendered through the engine

class GaussianRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    context_ = create_offscreen_context(64, 64);
    engine_ = create_gl_engine(std::filesystem::path(SS_SOURCE_DIR) / "resources" / "shaders");
    settings_.show_grid = settings_.show_axes = settings_.show_cameras = false;
    settings_.strand_style = StrandStyle::Gaussians;
    settings_.strand_color = StrandColorMode::Uniform;
    settings_.uniform_color = {0.6f, 0.5f, 0.4f};
  }
  void TearDown() override {
    engine_.reset();
    context_.reset();
  }

  // A camera on +z looking at (x, 0, 0), focal length kFocal pixels.
  static ViewCamera camera_at(float x, float distance) {
    ViewCamera c;
    c.width = c.height = kSize;
    c.eye = {x, 0.f, distance};
    c.view = look_at(c.eye, {x, 0.f, 0.f}, {0.f, 1.f, 0.f});
    c.near_plane = 0.01f;
    c.far_plane = 10.f;
    c.projection =
        perspective(2.f * std::atan(0.5f * kSize / kFocal), 1.f, c.near_plane, c.far_plane);
    return c;
  }

  // Per-pixel alpha (1 − the weight of the background) from renders over black and over white,
  // which does not depend on the strands' shading.
  std::vector<float> alpha_image(const Scene& scene, const ViewCamera& camera,
                                 const std::string& name) {
    ViewSettings s = settings_;
    s.background = Eigen::Vector3f::Zero();
    engine_->render(scene, camera, s);
    const Image8 black = engine_->read_pixels();
    s.background = Eigen::Vector3f::Ones();
    engine_->render(scene, camera, s);
    const Image8 white = engine_->read_pixels();
    images_.push_back({name + "_black.png", black});
    images_.push_back({name + "_white.png", white});
    std::vector<float> alpha(static_cast<std::size_t>(kSize) * kSize);
    for (std::size_t i = 0; i < alpha.size(); ++i) {
      float sum = 0;
      for (int c = 0; c < 3; ++c)
        sum += static_cast<float>(white.pixels[i * 4 + c]) - black.pixels[i * 4 + c];
      alpha[i] = 1.f - sum / (3.f * 255.f);
    }
    return alpha;
  }
  double coverage(const Scene& scene, const ViewCamera& camera, const std::string& name) {
    const std::vector<float> a = alpha_image(scene, camera, name);
    return std::accumulate(a.begin(), a.end(), 0.0);
  }
  void write_images() {
    const auto dir = test::output_dir("gaussian_splats");
    for (const auto& [name, image] : images_) write_png(dir / name, image);
    ADD_FAILURE() << "images written to " << dir;
  }

  static constexpr int kSize = 384;
  static constexpr float kFocal = 400.f;  // pixels
  std::unique_ptr<OffscreenContext> context_;
  std::unique_ptr<RenderEngine> engine_;
  ViewSettings settings_;
  std::vector<std::pair<std::string, Image8>> images_;
};

// A comb of `count` vertical strands `spacing` apart in the plane z = `z`, centred on x = 0,
// `length` long, `points` points each.
std::shared_ptr<StrandSetData> comb(int count, float spacing, float length, int points,
                                    float z = 0.f) {
  auto s = std::make_shared<StrandSetData>(StrandSetData::uniform(count, points));
  for (int k = 0; k < count; ++k)
    for (int i = 0; i < points; ++i)
      s->positions.row(s->offsets[k] + i) << (k - 0.5f * (count - 1)) * spacing,
          0.5f * length - length * i / (points - 1), z;
  return s;
}

TEST_F(GaussianRenderTest, MipFilterKeepsCoverageWhenZoomedOut) {
  // Zoomed in, the hair radius is σ = r f / d = 1.6 px across; 8x farther it is 0.2 px, where
  // point-sampling the raw Gaussian aliases. The strands are 16 px apart zoomed in, so exactly
  // 2 px apart 8x farther (4 px at 4x): every strand has the same sub-pixel phase, which a pan of
  // the camera sets, and the comparison is made at several phases.
  constexpr float kIn = 0.125f;
  Scene scene;
  scene.add("comb", comb(16, 16.f * kIn / kFocal, 0.08f, 41));
  struct Row {
    bool mip;
    float zoom, phase;
    double ratio;
  };
  std::vector<Row> rows;
  for (const bool mip : {true, false}) {
    settings_.mip_filter = mip;
    const std::string tag = mip ? "mip" : "raw";
    const double in = coverage(scene, camera_at(0.f, kIn), tag + "_in");
    ASSERT_GT(in, 1000.0);
    for (const float zoom : {4.f, 8.f})
      for (const float phase : {0.f, 0.25f, 0.5f}) {
        const float out_distance = kIn * zoom;
        const float shift = phase * out_distance / kFocal;  // a pan of `phase` pixels
        const double out = coverage(scene, camera_at(shift, out_distance),
                                    tag + "_out_x" + std::to_string(static_cast<int>(zoom)) +
                                        "_phase" + std::to_string(static_cast<int>(phase * 100)));
        rows.push_back({mip, zoom, phase, out * zoom * zoom / in});
      }
  }
  // Bounds on |log ratio|: within 20 % with the filter at both zooms; without it, off by more
  // than a factor of 2 at some phase 8x out (4x out, σ = 0.4 px still samples well enough).
  double mip_worst = 0, raw_worst_far = 0;
  for (const Row& r : rows) {
    std::printf("  %s x%.0f phase %.2f px: coverage_out x zoom^2 / coverage_in = %.3f\n",
                r.mip ? "mip" : "raw", r.zoom, r.phase, r.ratio);
    const double error = std::abs(std::log(r.ratio));
    if (r.mip) mip_worst = std::max(mip_worst, error);
    if (!r.mip && r.zoom == 8.f) raw_worst_far = std::max(raw_worst_far, error);
  }
  EXPECT_LT(mip_worst, std::log(1.2));
  EXPECT_GT(raw_worst_far, std::log(2.0));
  if (HasFailure()) write_images();
}

TEST_F(GaussianRenderTest, SortsOnlyWhenTheViewOrTheStrandsChange) {
  Scene scene;
  const NodeId hair = scene.add("comb", comb(50, 2e-3f, 0.08f, 21));
  const ViewCamera near = camera_at(0.f, 0.3f);
  engine_->render(scene, near, settings_);
  EXPECT_EQ(engine_->stats().uploads, 1u);
  EXPECT_EQ(engine_->stats().splat_sorts, 1u);
  EXPECT_EQ(engine_->stats().segments_drawn, 50u * 20);
  const Image8 first = engine_->read_pixels();
  engine_->render(scene, near, settings_);
  EXPECT_EQ(engine_->stats().uploads, 0u);
  EXPECT_EQ(engine_->stats().splat_sorts, 0u);
  EXPECT_EQ(engine_->read_pixels().pixels, first.pixels);
  // Colour, radius and filter are uniforms: no upload, no sort.
  ViewSettings thicker = settings_;
  thicker.gaussian_radius_m = 1e-3f;
  thicker.mip_filter = false;
  engine_->render(scene, near, thicker);
  EXPECT_EQ(engine_->stats().uploads + engine_->stats().splat_sorts, 0u);
  EXPECT_NE(engine_->read_pixels().pixels, first.pixels);
  engine_->render(scene, camera_at(0.01f, 0.3f), settings_);
  EXPECT_EQ(engine_->stats().splat_sorts, 1u);
  scene.set_payload(hair, comb(40, 2e-3f, 0.08f, 21));
  engine_->render(scene, near, settings_);
  EXPECT_EQ(engine_->stats().uploads, 1u);
  EXPECT_EQ(engine_->stats().splat_sorts, 1u);
  // Level of detail: a tenth of the strands, in whole strands.
  settings_.strand_fraction = 0.1f;
  engine_->render(scene, near, settings_);
  EXPECT_EQ(engine_->stats().segments_drawn, 4u * 20);
  EXPECT_EQ(engine_->stats().splat_sorts, 1u);
}

TEST_F(GaussianRenderTest, NearSplatsAreBlendedOverFarOnes) {
  // Two overlapping combs at different depths, one red, one blue: whichever order the strands
  // have in the set, the near colour dominates where they overlap.
  settings_.strand_color = StrandColorMode::Stored;
  settings_.background = Eigen::Vector3f::Zero();
  auto make = [](bool red_first) {
    auto red = comb(9, 1e-3f, 0.05f, 11, 0.f);
    auto blue = comb(9, 1e-3f, 0.05f, 11, -0.02f);
    std::vector<std::vector<Eigen::Vector3f>> lines;
    for (const auto* set :
         red_first ? std::array{red.get(), blue.get()} : std::array{blue.get(), red.get()})
      for (std::size_t s = 0; s < set->strand_count(); ++s) {
        lines.emplace_back();
        for (std::uint32_t i = set->offsets[s]; i < set->offsets[s + 1]; ++i)
          lines.back().push_back(set->positions.row(i).transpose());
      }
    auto out = std::make_shared<StrandSetData>(StrandSetData::from_polylines(lines));
    out->colors.resize(static_cast<Eigen::Index>(out->point_count()), 3);
    for (Eigen::Index i = 0; i < out->colors.rows(); ++i) {
      const bool is_red = (out->positions(i, 2) == 0.f);
      out->colors.row(i) = is_red ? Eigen::RowVector3f(1, 0, 0) : Eigen::RowVector3f(0, 0, 1);
    }
    return out;
  };
  settings_.gaussian_radius_m = 1e-3f;  // wide enough that neighbouring strands overlap
  for (const bool red_first : {true, false}) {
    Scene scene;
    scene.add("combs", make(red_first));
    engine_->render(scene, camera_at(0.f, 0.15f), settings_);
    const Image8 image = engine_->read_pixels();
    images_.push_back({red_first ? "order_red_first.png" : "order_blue_first.png", image});
    const std::uint8_t* centre = &image.pixels[(kSize / 2 * kSize + kSize / 2) * 4];
    EXPECT_GT(centre[0], 3 * centre[2] + 20) << "red first: " << red_first;
  }
  if (HasFailure()) write_images();
}

TEST_F(GaussianRenderTest, MeshesInFrontHideSplats) {
  auto wall = [](float z) {
    auto mesh = std::make_shared<MeshData>();
    TriMesh& m = mesh->mesh;
    const auto a = m.add_vertex({-1, -1, z}), b = m.add_vertex({1, -1, z}),
               c = m.add_vertex({1, 1, z}), d = m.add_vertex({-1, 1, z});
    m.add_face(a, b, c);
    m.add_face(a, c, d);
    mesh->update_normals();
    return mesh;
  };
  const ViewCamera camera = camera_at(0.f, 0.3f);
  for (const float z : {0.05f, -0.05f}) {
    Scene only_wall, both;
    only_wall.add("wall", wall(z));
    // The strands come first in the scene order and still end up correctly occluded.
    both.add("comb", comb(30, 2e-3f, 0.08f, 21));
    both.add("wall", wall(z));
    engine_->render(only_wall, camera, settings_);
    const Image8 wall_image = engine_->read_pixels();
    engine_->render(both, camera, settings_);
    const Image8 both_image = engine_->read_pixels();
    if (z > 0)
      EXPECT_EQ(both_image.pixels, wall_image.pixels) << "a wall in front hides the strands";
    else
      EXPECT_NE(both_image.pixels, wall_image.pixels) << "a wall behind does not";
  }
}

}  // namespace
}  // namespace ss
