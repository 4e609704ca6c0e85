// Tests of the synthetic-capture renderer: strand directions and masks, occlusion by a mesh,
// shading variation, lens distortion, determinism, tiny images and bad input.
#include "core/synthetic/capture_render.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

namespace ss::synthetic {
namespace {

using Vec3 = Eigen::Vector3f;

// A camera at the origin looking down +z (world = camera coordinates), f = size pixels.
Camera front_camera(int width, int height, double f) {
  Camera c;
  c.name = "test";
  c.width = width;
  c.height = height;
  c.fx = c.fy = f;
  c.cx = 0.5 * width;
  c.cy = 0.5 * height;
  return c;
}

// A camera at `centre` looking at `target`, image y along world -y as far as possible.
Camera look_at(Eigen::Vector3d centre, Eigen::Vector3d target, int width, int height, double f) {
  Camera c = front_camera(width, height, f);
  const Eigen::Vector3d z = (target - centre).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitY()).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r << x.transpose(), y.transpose(), z.transpose();
  c.rotation = Eigen::Quaterniond(r);
  c.translation = -(r * centre);
  return c;
}

// The world point at depth z that `cam` (identity pose) sees at pixel (u, v).
Vec3 unproject(const Camera& cam, double u, double v, double z) {
  return Vec3(static_cast<float>((u - cam.cx) / cam.fx * z),
              static_cast<float>((v - cam.cy) / cam.fy * z), static_cast<float>(z));
}

// A straight strand of `points` points from pixel a to pixel b at depth z.
StrandSetData line_strand(const Camera& cam, Eigen::Vector2d a, Eigen::Vector2d b, double z,
                          int points = 2) {
  std::vector<Eigen::Vector3f> line;
  for (int i = 0; i < points; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / (points - 1));
    line.push_back(unproject(cam, p.x(), p.y(), z));
  }
  return StrandSetData::from_polylines({line});
}

// A square of two triangles at depth z covering pixels [u0, u1] x [v0, v1] of `cam`.
MeshData square(const Camera& cam, double u0, double v0, double u1, double v1, double z) {
  MeshData m;
  std::vector<TriMesh::VertexHandle> vh;
  for (const auto& [u, v] : {std::pair{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}}) {
    const Vec3 p = unproject(cam, u, v, z);
    vh.push_back(m.mesh.add_vertex(TriMesh::Point(p.x(), p.y(), p.z())));
  }
  m.mesh.add_face(vh[0], vh[1], vh[2]);
  m.mesh.add_face(vh[0], vh[2], vh[3]);
  m.update_normals();
  return m;
}

double angle_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), M_PI);
  return std::min(d, M_PI - d);
}

std::size_t count_set(const std::vector<std::uint8_t>& mask) {
  std::size_t n = 0;
  for (auto v : mask) n += v != 0;
  return n;
}

TEST(CaptureRender, SingleStrandDirectionAndMask) {
  const Camera cam = front_camera(64, 64, 64);
  for (double deg : {0.0, 17.0, 45.0, 90.0, 120.0, 163.0}) {
    SCOPED_TRACE(deg);
    const double a = deg * M_PI / 180;
    // The orientation-map convention: the strand runs along (sin a, cos a), x right, y down.
    const Eigen::Vector2d d(std::sin(a), std::cos(a)), c(32.3, 31.6);
    const StrandSetData strand = line_strand(cam, c - 22 * d, c + 22 * d, 1.0, 12);
    const CaptureImage img = render_strand_directions(cam, nullptr, strand);
    ASSERT_EQ(img.width, 64);
    ASSERT_EQ(img.height, 64);
    ASSERT_EQ(img.direction.size(), 64u * 64u);
    EXPECT_TRUE(img.rgb.empty());
    std::size_t on_line = 0, masked = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const std::size_t p = static_cast<std::size_t>(y) * 64 + x;
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        const double along = (q - c).dot(d);
        const double across = std::abs((q - c).x() * d.y() - (q - c).y() * d.x());
        const bool inside = std::abs(along) < 21 && across < 0.3;
        const bool far = across > 1.5 || std::abs(along) > 23.5;
        if (img.hair_mask[p]) ++masked;
        if (inside) {
          ++on_line;
          EXPECT_EQ(img.hair_mask[p], 255) << x << ", " << y;
          ASSERT_TRUE(std::isfinite(img.direction[p])) << x << ", " << y;
          EXPECT_LT(angle_distance(img.direction[p], a), 1e-4) << x << ", " << y;
          EXPECT_GE(img.direction[p], 0.0f);
          EXPECT_LT(img.direction[p], static_cast<float>(M_PI));
        }
        if (far) {
          EXPECT_EQ(img.hair_mask[p], 0) << x << ", " << y;
          EXPECT_TRUE(std::isnan(img.direction[p])) << x << ", " << y;
        }
        EXPECT_EQ(img.body_mask[p], 0);
      }
    EXPECT_GT(on_line, 20u);
    // About length x width (44 x 1.4 pixels) of the image is hair.
    EXPECT_GT(masked, 40u);
    EXPECT_LT(masked, 110u);
  }
}

TEST(CaptureRender, WidthSetsTheMaskWidth) {
  const Camera cam = front_camera(64, 64, 64);
  // x = 32.3 keeps every sample clear of the strand's edges.
  const StrandSetData strand = line_strand(cam, {32.3, 4}, {32.3, 60}, 1.0);
  for (float width : {1.0f, 3.0f, 6.0f}) {
    CaptureRenderOptions o;
    o.strand_width = width;
    o.fill_mask_holes = false;
    const CaptureImage img = render_strand_directions(cam, nullptr, strand, o);
    // Row 32: the strand's x extent is [32.3 - w/2, 32.3 + w/2]; pixels more than half covered.
    int count = 0;
    for (int x = 0; x < 64; ++x) count += img.hair_mask[32 * 64 + x] != 0;
    EXPECT_EQ(count, static_cast<int>(width)) << width;
  }
}

TEST(CaptureRender, MeshHidesStrandsBehindIt) {
  const Camera cam = front_camera(80, 60, 70);
  // A card over the left half at depth 1; one strand behind it, one in front, both horizontal.
  const MeshData card = square(cam, -5, -5, 40, 65, 1.0);
  StrandSetData behind = line_strand(cam, {5, 20.5}, {75, 20.5}, 1.5, 8);
  StrandSetData front = line_strand(cam, {5, 40.5}, {75, 40.5}, 0.8, 8);
  std::vector<std::vector<Vec3>> lines;
  for (const StrandSetData* s : {&behind, &front}) {
    std::vector<Vec3> l;
    for (Eigen::Index i = 0; i < s->positions.rows(); ++i)
      l.push_back(s->positions.row(i).transpose());
    lines.push_back(l);
  }
  const StrandSetData both = StrandSetData::from_polylines(lines);
  const CaptureImage img = render_capture(cam, &card, both);
  ASSERT_EQ(img.rgb.size(), 80u * 60u * 3u);
  for (int x = 0; x < 80; ++x) {
    const std::size_t hidden = static_cast<std::size_t>(20) * 80 + x;
    const std::size_t shown = static_cast<std::size_t>(40) * 80 + x;
    const bool on_card = x < 40;
    if (x < 6 || x > 73) continue;  // the strand ends
    EXPECT_EQ(img.hair_mask[hidden] != 0, !on_card) << x;
    EXPECT_EQ(std::isnan(img.direction[hidden]), on_card) << x;
    EXPECT_EQ(img.hair_mask[shown], 255) << x;
    EXPECT_NEAR(img.direction[shown], M_PI / 2, 1e-4) << x;
  }
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x)
      EXPECT_EQ(img.body_mask[static_cast<std::size_t>(y) * 80 + x] != 0, x < 40) << x << ", " << y;
  // Skin, hair and background differ.
  const auto rgb = [&](int x, int y) {
    const std::size_t p = (static_cast<std::size_t>(y) * 80 + x) * 3;
    return Eigen::Vector3i(img.rgb[p], img.rgb[p + 1], img.rgb[p + 2]);
  };
  EXPECT_GT((rgb(20, 10) - rgb(60, 10)).cwiseAbs().sum(), 100);  // skin vs background
  EXPECT_GT((rgb(60, 40) - rgb(60, 10)).cwiseAbs().sum(), 20);   // hair vs background
  EXPECT_GT((rgb(20, 10) - rgb(20, 40)).cwiseAbs().sum(), 60);   // skin vs hair
}

TEST(CaptureRender, HeadHidesHairBehindIt) {
  const MeshData head = make_head_bust();
  // Looking at the face from 1 m; a vertical strand 30 cm behind the head's centre.
  const Camera cam = look_at({0, 0, 1}, {0, 0, 0}, 96, 96, 160);
  ASSERT_NEAR(cam.project({0, 0, 0}).x(), 48, 1e-9);
  ASSERT_LT(cam.project({0, 0.1, 0}).y(), 48);  // up is up
  std::vector<Vec3> line;
  for (int i = 0; i <= 20; ++i) line.push_back(Vec3(0.0f, 0.25f - 0.025f * i, -0.3f));
  const StrandSetData strand = StrandSetData::from_polylines({line});
  const CaptureImage with_head = render_strand_directions(cam, &head, strand);
  const CaptureImage alone = render_strand_directions(cam, nullptr, strand);
  std::size_t hidden = 0, shown = 0, visible_alone = 0;
  for (std::size_t p = 0; p < alone.direction.size(); ++p) {
    if (!alone.hair_mask[p]) continue;
    ++visible_alone;
    EXPECT_LT(angle_distance(alone.direction[p], 0), 1e-3);
    if (with_head.body_mask[p]) {
      hidden += std::isnan(with_head.direction[p]);
      EXPECT_TRUE(std::isnan(with_head.direction[p])) << p;
      EXPECT_EQ(with_head.hair_mask[p], 0) << p;
    } else {
      shown += with_head.hair_mask[p] != 0;
    }
  }
  EXPECT_GT(visible_alone, 40u);
  EXPECT_GT(hidden, 20u);  // the head covers much of it
  EXPECT_GT(shown, 3u);    // the part above the crown shows
}

TEST(CaptureRender, AlbedoVariesPerStrand) {
  const Camera cam = front_camera(96, 64, 96);
  // 40 parallel vertical strands 2 pixels apart at the same depth, lit by ambient light only.
  std::vector<std::vector<Vec3>> lines;
  for (int i = 0; i < 40; ++i) {
    std::vector<Vec3> l;
    for (int k = 0; k <= 10; ++k) l.push_back(unproject(cam, 8.5 + 2 * i, 4 + 5.6 * k, 1.0));
    lines.push_back(l);
  }
  const StrandSetData hair = StrandSetData::from_polylines(lines);
  const auto column_spread = [&](CaptureRenderOptions o) {
    o.lights.clear();
    o.ambient = 1;
    const CaptureImage img = render_capture(cam, nullptr, hair, o);
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 40; ++i) {
      const std::size_t p = (static_cast<std::size_t>(32) * 96 + 8 + 2 * i) * 3;
      const double v = img.rgb[p] + img.rgb[p + 1] + img.rgb[p + 2];
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    return hi - lo;
  };
  CaptureRenderOptions flat;
  flat.albedo_jitter = 0;
  EXPECT_EQ(column_spread(flat), 0);
  EXPECT_GT(column_spread(CaptureRenderOptions{}), 40);
  CaptureRenderOptions other_seed;
  other_seed.seed = 2;
  EXPECT_GT(column_spread(other_seed), 40);
}

TEST(CaptureRender, KajiyaKayDiffuseFollowsTheTangent) {
  // A single straight strand has no hair-shell normal: only sin(T, L) matters.
  const Camera cam = front_camera(64, 64, 64);
  const StrandSetData strand = line_strand(cam, {32.5, 4}, {32.5, 60}, 1.0, 8);
  CaptureRenderOptions lit;
  lit.albedo_jitter = 0;
  lit.primary_specular = lit.secondary_specular = 0;
  lit.ambient = 0;
  lit.strand_width = 3;
  lit.lights = {{Vec3(0, -1, -0.05f), Vec3::Ones()}};  // from above: along the strand
  const CaptureImage along = render_capture(cam, nullptr, strand, lit);
  lit.lights = {{Vec3(-1, 0, -0.05f), Vec3::Ones()}};  // from the side: across it
  const CaptureImage across = render_capture(cam, nullptr, strand, lit);
  const std::size_t p = (static_cast<std::size_t>(32) * 64 + 32) * 3;
  EXPECT_LT(along.rgb[p] + 40, across.rgb[p]);
}

TEST(CaptureRender, HighlightVariesAlongACurvedStrand) {
  // A strand bending through a half circle: the highlight is brightest where the tangent is
  // perpendicular to the half vector, so it changes along the strand.
  const Camera cam = front_camera(96, 96, 96);
  std::vector<Vec3> arc;
  for (int i = 0; i <= 60; ++i) {
    const double t = M_PI * i / 60;
    arc.push_back(unproject(cam, 48 + 36 * std::cos(t), 48 + 36 * std::sin(t), 1.0));
  }
  const StrandSetData strand = StrandSetData::from_polylines({arc});
  CaptureRenderOptions o;
  o.albedo_jitter = 0;
  o.strand_width = 3;  // arc pixels fully covered
  const CaptureImage shiny = render_capture(cam, nullptr, strand, o);
  o.primary_specular = o.secondary_specular = 0;
  const CaptureImage matte = render_capture(cam, nullptr, strand, o);
  double lo = 1e9, hi = -1e9;
  for (int i = 3; i <= 57; ++i) {
    const double t = M_PI * i / 60;
    const int x = static_cast<int>(48 + 36 * std::cos(t));
    const int y = static_cast<int>(48 + 36 * std::sin(t));
    const std::size_t p = (static_cast<std::size_t>(y) * 96 + x) * 3;
    ASSERT_EQ(shiny.hair_mask[p / 3], 255) << i;
    double highlight = 0;
    for (int c = 0; c < 3; ++c) highlight += shiny.rgb[p + c] - matte.rgb[p + c];
    EXPECT_GE(highlight, 0) << i;
    lo = std::min(lo, highlight), hi = std::max(hi, highlight);
  }
  EXPECT_GT(hi, 60);
  EXPECT_GT(hi - lo, 40);
}

TEST(CaptureRender, LensDistortionMovesPoints) {
  Camera cam = front_camera(80, 80, 80);
  // A short vertical strand at pixel column 70.5 without distortion (normalised x = 0.38125).
  const StrandSetData strand = line_strand(cam, {70.5, 37}, {70.5, 43}, 1.0);
  const CaptureImage plain = render_strand_directions(cam, nullptr, strand);
  EXPECT_EQ(plain.hair_mask[40 * 80 + 70], 255);
  const double x = 30.5 / 80;
  for (double k : {0.2, 1.5}) {
    SCOPED_TRACE(k);
    cam.model = CameraModel::SimpleRadial;
    cam.distortion = {k};
    const int column = static_cast<int>(40 + 80 * x * (1 + k * x * x));  // 71 and 77
    const CaptureImage bent = render_strand_directions(cam, nullptr, strand);
    EXPECT_EQ(bent.hair_mask[40 * 80 + column], 255);
    EXPECT_EQ(bent.hair_mask[40 * 80 + 70], 0);
    EXPECT_NEAR(bent.direction[40 * 80 + column], 0, 0.05);
  }
  cam.model = CameraModel::OpenCV;  // wrong number of coefficients
  EXPECT_THROW(render_strand_directions(cam, nullptr, strand), std::invalid_argument);
  cam.distortion = {0, 0, 0, 0};
  EXPECT_EQ(render_strand_directions(cam, nullptr, strand).hair_mask, plain.hair_mask);
}

TEST(CaptureRender, SameBytesForAnyThreadCount) {
  const MeshData head = make_head_bust();
  HairParams p = hair_params(HairPreset::Wavy);
  p.strands = 400;
  const StrandSetData hair = grow_hairstyle(head, p);
  const Camera cam = look_at({0.54, 0.1, -0.72}, {0, -0.05, 0}, 97, 83, 150);
  const CaptureImage parallel = render_capture(cam, &head, hair);
  CaptureImage serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = render_capture(cam, &head, hair);
  }
  EXPECT_EQ(parallel.rgb, serial.rgb);
  EXPECT_EQ(parallel.hair_mask, serial.hair_mask);
  EXPECT_EQ(parallel.body_mask, serial.body_mask);
  ASSERT_EQ(parallel.direction.size(), serial.direction.size());
  EXPECT_EQ(std::memcmp(parallel.direction.data(), serial.direction.data(),
                        sizeof(float) * serial.direction.size()),
            0);
  EXPECT_GT(count_set(parallel.hair_mask), 300u);
  EXPECT_GT(count_set(parallel.body_mask), 1000u);
  // The direction pass alone sees the same strands.
  const CaptureImage directions = render_strand_directions(cam, &head, hair);
  EXPECT_EQ(directions.hair_mask, parallel.hair_mask);
  EXPECT_EQ(std::memcmp(directions.direction.data(), parallel.direction.data(),
                        sizeof(float) * serial.direction.size()),
            0);
}

TEST(CaptureRender, TinyImagesAndSampleCounts) {
  const StrandSetData strand =
      StrandSetData::from_polylines({{Vec3(-0.2f, -0.2f, 1), Vec3(0.2f, 0.2f, 1)}});
  for (const auto& [w, h] : {std::pair{1, 1}, {2, 3}, {1, 50}, {33, 1}, {65, 33}}) {
    for (int samples : {1, 2, 8}) {
      SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " samples " +
                   std::to_string(samples));
      Camera cam = front_camera(w, h, std::max(w, h));
      CaptureRenderOptions o;
      o.samples = samples;
      const CaptureImage img = render_capture(cam, nullptr, strand, o);
      EXPECT_EQ(img.width, w);
      EXPECT_EQ(img.height, h);
      const std::size_t n = static_cast<std::size_t>(w) * h;
      EXPECT_EQ(img.rgb.size(), 3 * n);
      EXPECT_EQ(img.hair_mask.size(), n);
      EXPECT_EQ(img.body_mask.size(), n);
      EXPECT_EQ(img.direction.size(), n);
    }
  }
  // The diagonal crosses the centre of a 1 x 1 image.
  CaptureRenderOptions o;
  o.strand_width = 2;
  const CaptureImage one = render_strand_directions(front_camera(1, 1, 1), nullptr, strand, o);
  EXPECT_EQ(one.hair_mask[0], 255);
  EXPECT_NEAR(one.direction[0], M_PI / 4, 1e-4);
}

TEST(CaptureRender, StrandsThroughTheCameraPlaneAreClipped) {
  const Camera cam = front_camera(64, 64, 64);
  // From behind the camera to 1 m in front of it at y = 0 (the image ray from the principal point
  // to the right, on the border of rows 31 and 32), and one strand entirely behind the camera.
  const StrandSetData hair =
      StrandSetData::from_polylines({{Vec3(0.05f, 0.0f, -1.0f), Vec3(0.05f, 0.0f, 1.0f)},
                                     {Vec3(-0.3f, 0.1f, -0.5f), Vec3(0.3f, 0.1f, -0.5f)}});
  const CaptureImage img = render_capture(cam, nullptr, hair);
  // It appears from (35.2, 32) to the right edge, nowhere else.
  for (int r : {31, 32})
    for (int x = 37; x < 64; ++x) {
      EXPECT_EQ(img.hair_mask[r * 64 + x], 255) << x;
      EXPECT_LT(angle_distance(img.direction[r * 64 + x], M_PI / 2), 1e-3) << x;
    }
  std::size_t elsewhere = 0;
  for (int r = 0; r < 64; ++r)
    for (int x = 0; x < 64; ++x)
      if ((r != 31 && r != 32) || x < 35) elsewhere += img.hair_mask[r * 64 + x] != 0;
  EXPECT_EQ(elsewhere, 0u);
}

TEST(CaptureRender, RejectsBadInput) {
  const StrandSetData strand = StrandSetData::from_polylines({{Vec3(0, 0, 1), Vec3(0.1f, 0, 1)}});
  const Camera good = front_camera(16, 16, 16);
  EXPECT_NO_THROW(render_capture(good, nullptr, strand));
  Camera bad = good;
  bad.width = 0;
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);
  bad = good;
  bad.height = 20000;
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);
  bad = good;
  bad.fx = 0;
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);
  bad = good;
  bad.cy = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);
  bad = good;
  bad.rotation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);
  bad = good;
  bad.translation.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(render_capture(bad, nullptr, strand), std::invalid_argument);

  StrandSetData broken = strand;
  broken.offsets.back() = 7;
  EXPECT_THROW(render_capture(good, nullptr, broken), std::invalid_argument);
  broken = strand;
  broken.positions(1, 0) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(render_capture(good, nullptr, broken), std::invalid_argument);

  for (auto edit : std::vector<void (*)(CaptureRenderOptions&)>{
           [](CaptureRenderOptions& o) { o.samples = 0; },
           [](CaptureRenderOptions& o) { o.samples = 9; },
           [](CaptureRenderOptions& o) { o.strand_width = 0; },
           [](CaptureRenderOptions& o) { o.strand_width = std::nanf(""); },
           [](CaptureRenderOptions& o) { o.primary_exponent = 7; },
           [](CaptureRenderOptions& o) { o.albedo_jitter = 1; },
           [](CaptureRenderOptions& o) { o.skin_albedo.x() = 2; },
           [](CaptureRenderOptions& o) { o.lights[0].direction = Vec3::Zero(); },
           [](CaptureRenderOptions& o) { o.depth_bias = -1; }}) {
    CaptureRenderOptions o;
    edit(o);
    EXPECT_THROW(render_capture(good, nullptr, strand, o), std::invalid_argument);
  }

  // Empty inputs are fine: nothing to draw.
  const CaptureImage empty = render_capture(good, nullptr, StrandSetData{});
  EXPECT_EQ(count_set(empty.hair_mask), 0u);
  MeshData no_faces;
  const CaptureImage bare = render_capture(good, &no_faces, strand);
  EXPECT_EQ(count_set(bare.body_mask), 0u);
}

}  // namespace
}  // namespace ss::synthetic
