#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace fs = std::filesystem;

namespace ss {
namespace {

using Bytes = std::vector<std::uint8_t>;

void spit(const fs::path& p, const std::string& text) {
  // A new file each time: ext4 flushes a file truncated and rewritten in place on close, which
  // makes thousands of rewrites slow.
  fs::remove(p);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

void spit(const fs::path& p, const Bytes& bytes) {
  // A new file each time: ext4 flushes a file truncated and rewritten in place on close, which
  // makes thousands of rewrites slow.
  fs::remove(p);
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <class T>
void put(Bytes& out, T v) {
  std::uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.insert(out.end(), b, b + sizeof(T));
}

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// A COLMAP model as plain records, written out by hand in both encodings.
struct TCamera {
  std::uint32_t id;
  std::int32_t model_id;
  std::string model;
  std::uint64_t width, height;
  std::vector<double> params;
};
struct TImage {
  std::uint32_t id;
  std::array<double, 4> q;
  std::array<double, 3> t;
  std::uint32_t camera;
  std::string name;
  std::vector<std::tuple<double, double, std::int64_t>> points2d;
};
struct TPoint {
  std::uint64_t id;
  std::array<double, 3> xyz;
  std::array<std::uint8_t, 3> rgb;
  double error;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> track;
};
struct TModel {
  std::vector<TCamera> cameras;
  std::vector<TImage> images;
  std::vector<TPoint> points;
};

std::string cameras_text(const TModel& m) {
  std::string s =
      "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, "
      "HEIGHT, PARAMS[]\n# Number of cameras: " +
      std::to_string(m.cameras.size()) + "\n";
  for (const TCamera& c : m.cameras) {
    s.append(std::to_string(c.id)).append(" ").append(c.model).append(" ");
    s.append(std::to_string(c.width)).append(" ").append(std::to_string(c.height));
    for (double p : c.params) s.append(" ").append(num(p));
    s += "\n";
  }
  return s;
}

std::string images_text(const TModel& m) {
  std::string s = "# Image list with two lines of data per image:\n";
  for (const TImage& im : m.images) {
    s += std::to_string(im.id);
    for (double v : im.q) s.append(" ").append(num(v));
    for (double v : im.t) s.append(" ").append(num(v));
    s.append(" ").append(std::to_string(im.camera)).append(" ").append(im.name).append("\n");
    for (const auto& [x, y, id] : im.points2d)
      s.append(num(x))
          .append(" ")
          .append(num(y))
          .append(" ")
          .append(std::to_string(id))
          .append(" ");
    s += "\n";
  }
  return s;
}

std::string points_text(const TModel& m) {
  std::string s = "# 3D point list with one line of data per point:\n";
  for (const TPoint& p : m.points) {
    s += std::to_string(p.id);
    for (double v : p.xyz) s.append(" ").append(num(v));
    for (std::uint8_t c : p.rgb) s.append(" ").append(std::to_string(c));
    s.append(" ").append(num(p.error));
    for (const auto& [image, idx] : p.track)
      s.append(" ").append(std::to_string(image)).append(" ").append(std::to_string(idx));
    s += "\n";
  }
  return s;
}

Bytes cameras_bin(const TModel& m) {
  Bytes b;
  put<std::uint64_t>(b, m.cameras.size());
  for (const TCamera& c : m.cameras) {
    put<std::int32_t>(b, static_cast<std::int32_t>(c.id));
    put<std::int32_t>(b, c.model_id);
    put<std::uint64_t>(b, c.width);
    put<std::uint64_t>(b, c.height);
    for (double p : c.params) put<double>(b, p);
  }
  return b;
}

Bytes images_bin(const TModel& m) {
  Bytes b;
  put<std::uint64_t>(b, m.images.size());
  for (const TImage& im : m.images) {
    put<std::uint32_t>(b, im.id);
    for (double v : im.q) put<double>(b, v);
    for (double v : im.t) put<double>(b, v);
    put<std::uint32_t>(b, im.camera);
    b.insert(b.end(), im.name.begin(), im.name.end());
    b.push_back(0);
    put<std::uint64_t>(b, im.points2d.size());
    for (const auto& [x, y, id] : im.points2d) {
      put<double>(b, x);
      put<double>(b, y);
      put<std::int64_t>(b, id);
    }
  }
  return b;
}

Bytes points_bin(const TModel& m) {
  Bytes b;
  put<std::uint64_t>(b, m.points.size());
  for (const TPoint& p : m.points) {
    put<std::uint64_t>(b, p.id);
    for (double v : p.xyz) put<double>(b, v);
    for (std::uint8_t c : p.rgb) b.push_back(c);
    put<double>(b, p.error);
    put<std::uint64_t>(b, p.track.size());
    for (const auto& [image, idx] : p.track) {
      put<std::int32_t>(b, static_cast<std::int32_t>(image));
      put<std::int32_t>(b, static_cast<std::int32_t>(idx));
    }
  }
  return b;
}

void write_text(const fs::path& dir, const TModel& m) {
  spit(dir / "cameras.txt", cameras_text(m));
  spit(dir / "images.txt", images_text(m));
  spit(dir / "points3D.txt", points_text(m));
}

void write_binary(const fs::path& dir, const TModel& m) {
  spit(dir / "cameras.bin", cameras_bin(m));
  spit(dir / "images.bin", images_bin(m));
  spit(dir / "points3D.bin", points_bin(m));
}

std::array<double, 4> quat(double angle, Eigen::Vector3d axis) {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(angle, axis.normalized()));
  return {q.w(), q.x(), q.y(), q.z()};
}

// Every supported camera model, ids and image order scrambled, a name with spaces, 2D points
// and tracks.
TModel sample_model() {
  TModel m;
  m.cameras = {
      {7, 0, "SIMPLE_PINHOLE", 640, 480, {500.5, 320.25, 240.75}},
      {2, 1, "PINHOLE", 800, 600, {610.5, 612.25, 401.0, 299.5}},
      {3, 2, "SIMPLE_RADIAL", 1024, 768, {700.125, 512.0, 384.0, -0.05}},
      {4, 3, "RADIAL", 320, 240, {250.0, 160.5, 120.5, 0.01, -0.002}},
      {5, 4, "OPENCV", 1920, 1080, {1500.1, 1499.9, 960.2, 540.3, -0.1, 0.02, 0.001, -0.0005}},
  };
  m.images = {
      {10,
       quat(0.3, {1, 2, 3}),
       {0.1, -0.2, 3.5},
       5,
       "c.png",
       {{1.5, 2.5, 0}, {10, 20, -1}, {7, 8, 1}}},
      {3, quat(-1.2, {0, 1, 0}), {1e-3, 2, -4}, 7, "a.png", {}},
      {5, {0.5, 0.5, -0.5, 0.5}, {0, 0, 0}, 2, "sub dir/b 1.png", {}},
      {8, quat(2.5, {-1, 0.5, 0.25}), {-7, 8, 9}, 3, "d.jpg", {{100.25, 200.5, 1}}},
      // Not of unit length: COLMAP normalises on reading, so must the reader.
      {9, {2, 0, 0, 0}, {1, 1, 1}, 4, "e.jpg", {}},
  };
  m.points = {
      {1, {0.5, -1.5, 2.25}, {255, 0, 17}, 0.75, {{10, 0}, {8, 0}}},
      {0, {-3, 4, 5e-3}, {1, 2, 3}, 1.25, {{10, 2}}},
      {42, {1e3, -1e-3, 0}, {9, 9, 9}, 0, {}},
  };
  return m;
}

void expect_same_camera(const Camera& a, const Camera& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.model, b.model);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.distortion, b.distortion);
  EXPECT_EQ(a.rotation.coeffs(), b.rotation.coeffs());
  EXPECT_EQ(a.translation, b.translation);
  EXPECT_EQ(a.image_path, b.image_path);
}

TEST(ColmapModel, TextAndBinaryGiveTheSameRig) {
  const TModel m = sample_model();
  const fs::path text = test::fresh_output_dir("colmap_model", "text"),
                 bin = test::fresh_output_dir("colmap_model", "bin");
  write_text(text, m);
  write_binary(bin, m);
  const ColmapModel a = read_colmap_model(text, "/data/images");
  const ColmapModel b = read_colmap_model(bin, "/data/images");

  ASSERT_EQ(a.rig.cameras.size(), 5u);
  ASSERT_EQ(b.rig.cameras.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    expect_same_camera(a.rig.cameras[i], b.rig.cameras[i]);
  }
  ASSERT_EQ(a.points.rows(), 3);
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.colors, b.colors);

  // Cameras come in increasing image id, with the intrinsics of their COLMAP camera.
  const std::vector<Camera>& c = a.rig.cameras;
  EXPECT_EQ(c[0].name, "a.png");
  EXPECT_EQ(c[1].name, "sub dir/b 1.png");
  EXPECT_EQ(c[2].name, "d.jpg");
  EXPECT_EQ(c[3].name, "e.jpg");
  EXPECT_EQ(c[4].name, "c.png");
  EXPECT_EQ(c[1].image_path, (fs::path("/data/images") / "sub dir/b 1.png").string());

  EXPECT_EQ(c[0].model, CameraModel::SimplePinhole);
  EXPECT_EQ(c[0].width, 640);
  EXPECT_EQ(c[0].height, 480);
  EXPECT_EQ(c[0].fx, 500.5);
  EXPECT_EQ(c[0].fy, 500.5);
  EXPECT_EQ(c[0].cx, 320.25);
  EXPECT_EQ(c[0].cy, 240.75);
  EXPECT_TRUE(c[0].distortion.empty());

  EXPECT_EQ(c[1].model, CameraModel::Pinhole);
  EXPECT_EQ(c[1].fx, 610.5);
  EXPECT_EQ(c[1].fy, 612.25);
  EXPECT_EQ(c[1].cx, 401.0);
  EXPECT_EQ(c[1].cy, 299.5);

  EXPECT_EQ(c[2].model, CameraModel::SimpleRadial);
  EXPECT_EQ(c[2].fx, 700.125);
  EXPECT_EQ(c[2].fy, 700.125);
  EXPECT_EQ(c[2].cx, 512.0);
  EXPECT_EQ(c[2].distortion, std::vector<double>{-0.05});

  EXPECT_EQ(c[3].model, CameraModel::Radial);
  EXPECT_EQ(c[3].fy, 250.0);
  EXPECT_EQ(c[3].cy, 120.5);
  EXPECT_EQ(c[3].distortion, (std::vector<double>{0.01, -0.002}));
  EXPECT_EQ(c[3].rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());

  EXPECT_EQ(c[4].model, CameraModel::OpenCV);
  EXPECT_EQ(c[4].fx, 1500.1);
  EXPECT_EQ(c[4].fy, 1499.9);
  EXPECT_EQ(c[4].cx, 960.2);
  EXPECT_EQ(c[4].cy, 540.3);
  EXPECT_EQ(c[4].distortion, (std::vector<double>{-0.1, 0.02, 0.001, -0.0005}));
  const std::array<double, 4> q = m.images[0].q;
  EXPECT_NEAR(c[4].rotation.w(), q[0], 1e-15);
  EXPECT_NEAR(c[4].rotation.x(), q[1], 1e-15);
  EXPECT_NEAR(c[4].rotation.y(), q[2], 1e-15);
  EXPECT_NEAR(c[4].rotation.z(), q[3], 1e-15);
  EXPECT_EQ(c[4].translation, Eigen::Vector3d(0.1, -0.2, 3.5));

  EXPECT_EQ(a.points(0, 0), 0.5f);
  EXPECT_EQ(a.points(1, 2), 5e-3f);
  EXPECT_EQ(a.points(2, 0), 1e3f);
  EXPECT_EQ(a.colors[0], (std::array<std::uint8_t, 3>{255, 0, 17}));

  // Without an images folder there are no image paths.
  EXPECT_TRUE(read_colmap_model(bin).rig.cameras[0].image_path.empty());
}

TEST(ColmapModel, HandWrittenTextFile) {
  const fs::path dir = test::fresh_output_dir("colmap_model", "hand");
  spit(dir / "cameras.txt",
       "# Camera list with one line of data per camera:\r\n"
       "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\r\n"
       "\r\n"
       "1 PINHOLE 3072 2304 2559.81 2566.52 1536 1152\r\n"
       "  2\tSIMPLE_RADIAL 100 50 +80 50 25 1e-2  \r\n");
  spit(dir / "images.txt",
       "# Image list with two lines of data per image:\n"
       "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
       "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
       "1 0.851773 0.0165051 0.503764 -0.142941 -0.737434 1.02973 3.74354 1 P1180141.JPG\n"
       "2362.39 248.498 -1 1329.1 1009.52 5\n"
       "2 1 0 0 0 0 0 0 2 other.png\n");  // the last 2D-point line may be missing
  const ColmapModel m = read_colmap_model(dir / "images.txt");
  ASSERT_EQ(m.rig.cameras.size(), 2u);
  const Camera& a = m.rig.cameras[0];
  EXPECT_EQ(a.name, "P1180141.JPG");
  EXPECT_EQ(a.width, 3072);
  EXPECT_EQ(a.fx, 2559.81);
  EXPECT_EQ(a.fy, 2566.52);
  EXPECT_EQ(a.cx, 1536);
  EXPECT_NEAR(a.rotation.norm(), 1, 1e-15);
  EXPECT_NEAR(a.rotation.w(),
              0.851773 / Eigen::Vector4d(0.851773, 0.0165051, 0.503764, -0.142941).norm(), 1e-15);
  EXPECT_EQ(a.translation.z(), 3.74354);
  const Camera& b = m.rig.cameras[1];
  EXPECT_EQ(b.model, CameraModel::SimpleRadial);
  EXPECT_EQ(b.fx, 80);
  EXPECT_EQ(b.distortion, std::vector<double>{0.01});
  EXPECT_EQ(m.points.rows(), 0);  // the model has no points3D file
}

TEST(ColmapModel, FormatAndPathSelection) {
  TModel m = sample_model();
  const fs::path dir = test::fresh_output_dir("colmap_model", "both");
  write_text(dir, m);
  m.cameras[0].params[0] = 999;  // the binary copy differs, to tell them apart
  write_binary(dir, m);
  EXPECT_EQ(read_colmap_model(dir).rig.cameras[0].fx, 999);                     // folder: binary
  EXPECT_EQ(read_colmap_model(dir / "cameras.bin").rig.cameras[0].fx, 999);     // a .bin file
  EXPECT_EQ(read_colmap_model(dir / "points3D.txt").rig.cameras[0].fx, 500.5);  // a .txt file
  EXPECT_EQ(read_colmap_model(dir / "images.txt").points.rows(), 3);

  fs::remove(dir / "images.bin");
  EXPECT_EQ(read_colmap_model(dir).rig.cameras[0].fx, 500.5);  // no complete binary set

  EXPECT_THROW(read_colmap_model(dir / "nothing_here"), FileError);
  const fs::path empty = test::fresh_output_dir("colmap_model", "empty");
  EXPECT_THROW(read_colmap_model(empty), FileError);
  spit(empty / "notes.txt", std::string("x"));
  EXPECT_THROW(read_colmap_model(empty / "notes.txt"), FileError);
  EXPECT_THROW(read_colmap_model(empty / "cameras.txt"), FileError);  // missing file
}

// Reads `dir`, expecting a FileError in file `file` whose message contains `what`.
FileError expect_error(const fs::path& dir, const std::string& file, const std::string& what) {
  try {
    read_colmap_model(dir);
  } catch (const FileError& e) {
    EXPECT_EQ(e.path().filename(), file) << e.what();
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    return e;
  }
  ADD_FAILURE() << "no FileError containing '" << what << "'";
  return FileError(dir, "none");
}

TEST(ColmapModel, TextWithAnyLineEnds) {
  // Classic Mac OS (CR), Windows (CRLF) and Unix (LF) line ends, and a mix, read the same.
  const std::string cams = "# cameras\n1 PINHOLE 100 80 50 50 50 40\n";
  const std::string imgs = "# images\n1 1 0 0 0 0 0 0 1 a.png\n1 2 -1\n2 1 0 0 0 1 2 3 1 b.png\n\n";
  const std::string pts = "# points\n7 1 2 3 10 20 30 0.5 1 0\n";
  const auto with_ends = [](std::string text, const std::string& end) {
    std::string out;
    for (const char c : text) out += c == '\n' ? end : std::string(1, c);
    return out;
  };
  const fs::path dir = test::fresh_output_dir("colmap_model", "line_ends");
  for (const std::string end : {"\n", "\r", "\r\n"}) {
    SCOPED_TRACE(testing::PrintToString(end));
    spit(dir / "cameras.txt", with_ends(cams, end));
    spit(dir / "images.txt", with_ends(imgs, end));
    spit(dir / "points3D.txt", with_ends(pts, end));
    const ColmapModel m = read_colmap_model(dir);
    ASSERT_EQ(m.rig.cameras.size(), 2u);
    EXPECT_EQ(m.rig.cameras[1].name, "b.png");
    EXPECT_EQ(m.points.rows(), 1);
  }
}

TEST(ColmapModel, BadTextLinesNameTheLine) {
  const std::string cams =
      "# comment\n1 PINHOLE 100 80 50 50 50 40\n2 SIMPLE_PINHOLE 10 10 5 5 5\n";
  const std::string imgs =
      "# comment\n1 1 0 0 0 0 0 0 1 a.png\n1 2 3 1 2 4\n2 1 0 0 0 1 2 3 2 b.png\n\n";
  const std::string pts = "# comment\n7 1 2 3 10 20 30 0.5 1 0 1 1\n";
  struct Case {
    const char* file;
    std::string content;
    std::size_t line;
    const char* what;
  };
  const std::vector<Case> cases = {
      {"cameras.txt", "1 FOV 100 80 50 50 50 40 0.1\n", 1, "unsupported camera model FOV"},
      {"cameras.txt", "\n\n1 FISHEYE_X 100 80 50\n", 3, "unknown camera model 'FISHEYE_X'"},
      {"cameras.txt", "1 PINHOLE 100 80 50 50 50\n", 1,
       "PINHOLE takes 4 parameters, the line has 3"},
      {"cameras.txt", "1 OPENCV 100 80 1 1 1 1 0 0 0 0 0\n", 1, "takes 8 parameters"},
      {"cameras.txt", "1 PINHOLE 100 80 abc 50 50 40\n", 1, "'abc' is not a number"},
      {"cameras.txt", "1 PINHOLE 100 80 nan 50 50 40\n", 1, "not finite"},
      {"cameras.txt", "1 PINHOLE 100 80 1e999 50 50 40\n", 1, "out of range"},
      {"cameras.txt", "1 PINHOLE 0 80 50 50 50 40\n", 1, "not positive"},
      {"cameras.txt", "1 PINHOLE -5 80 50 50 50 40\n", 1, "not an unsigned integer"},
      {"cameras.txt", "1 PINHOLE 99999999999 80 50 50 50 40\n", 1, "too large"},
      {"cameras.txt", "1 PINHOLE 100 80 0 50 50 40\n", 1, "focal length is not positive"},
      {"cameras.txt", "1 SIMPLE_RADIAL 100 80 -3 50 40 0\n", 1, "focal length is not positive"},
      {"cameras.txt", cams + "1 PINHOLE 100 80 50 50 50 40\n", 4, "duplicate camera id 1"},
      {"cameras.txt", "x PINHOLE 100 80 50 50 50 40\n", 1, "camera id 'x'"},
      {"cameras.txt", "1 PINHOLE 100\n", 1, "expected CAMERA_ID"},
      {"images.txt", "1 1 0 0 0 0 0 0 1\n\n", 1, "expected IMAGE_ID"},
      {"images.txt", "# c\n1 1 0 0 0 0 0 0 9 a.png\n\n", 2, "unknown camera id 9"},
      {"images.txt", "1 0 0 0 0 0 0 0 1 a.png\n\n", 1, "quaternion is zero"},
      {"images.txt", "1 1 0 0 0 inf 0 0 1 a.png\n\n", 1, "not finite"},
      {"images.txt", imgs + "1 1 0 0 0 0 0 0 1 c.png\n\n", 6, "duplicate image id 1"},
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.png\n1 2 3 4\n", 2, "not (X, Y, POINT3D_ID) triples"},
      // A missing 2D-point line shows up as the next image line read as 2D points.
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.png\n2 1 0 0 0 0 0 0 1 b.png\n", 2, "triples"},
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.png\n1 y 3\n", 2, "'y' is not a number"},
      {"images.txt", "1 1 0 0 0 0 0 0 1 a.png\n1 2 -2\n", 2, "POINT3D_ID -2 is out of range"},
      {"points3D.txt", "7 1 2 3 10 20 256 0.5\n", 1, "colour 256 is out of range"},
      {"points3D.txt", "7 1 2 3 10 20 30 0.5 1\n", 1, "IMAGE_ID, POINT2D_IDX"},
      {"points3D.txt", "7 1 2 nan 10 20 30 0.5\n", 1, "not finite"},
      {"points3D.txt", "7 1 2 1e200 10 20 30 0.5\n", 1, "out of float range"},
      {"points3D.txt", "7 1 2 3 10 20 30 0.5 5 0\n", 1, "unknown image id 5"},
      {"points3D.txt", "7 1 2 3 10 20 30 0.5 1 2\n", 1, "2D point 2 of image 1, which has 2"},
      {"points3D.txt", "7 1 2 3 10 20 30 0.5 2 0\n", 1, "which has 0"},
      {"points3D.txt", pts + "\n7 1 2 3 10 20 30 0.5\n", 4, "duplicate point id 7"},
  };
  const fs::path dir = test::fresh_output_dir("colmap_model", "bad_text");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.content);
    spit(dir / "cameras.txt", cams);
    spit(dir / "images.txt", imgs);
    spit(dir / "points3D.txt", pts);
    ASSERT_NO_THROW(read_colmap_model(dir));
    spit(dir / c.file, c.content);
    const FileError e = expect_error(dir, c.file, c.what);
    EXPECT_EQ(e.line(), c.line);
    const std::string where = (dir / c.file).string() + ":" + std::to_string(c.line) + ": ";
    EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
  }
}

TEST(ColmapModel, TruncatedBinaryAtEveryCut) {
  const TModel m = sample_model();
  const fs::path dir = test::fresh_output_dir("colmap_model", "cut");
  const std::map<std::string, Bytes> files = {{"cameras.bin", cameras_bin(m)},
                                              {"images.bin", images_bin(m)},
                                              {"points3D.bin", points_bin(m)}};
  for (const auto& [name, bytes] : files) {
    write_binary(dir, m);
    ASSERT_NO_THROW(read_colmap_model(dir));
    for (std::size_t cut = 0; cut < bytes.size(); ++cut) {
      spit(dir / name, Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
      try {
        read_colmap_model(dir);
        ADD_FAILURE() << name << " cut at " << cut << " was accepted";
      } catch (const FileError& e) {
        EXPECT_EQ(e.path().filename(), name);
        ASSERT_TRUE(e.offset().has_value()) << e.what();
        EXPECT_LE(*e.offset(), cut);
      }
    }
    Bytes longer = bytes;
    longer.push_back(0);
    spit(dir / name, longer);
    EXPECT_EQ(expect_error(dir, name, "unexpected bytes after the last record").offset(),
              bytes.size());
  }
}

TEST(ColmapModel, HostileBinaryFields) {
  const fs::path dir = test::fresh_output_dir("colmap_model", "hostile");
  struct Case {
    const char* file;
    std::function<void(TModel&)> edit;
    const char* what;
  };
  const std::vector<Case> cases = {
      {"cameras.bin", [](TModel& m) { m.cameras[1].model_id = 5; },
       "unsupported camera model OPENCV_FISHEYE"},
      {"cameras.bin", [](TModel& m) { m.cameras[1].model_id = 99; }, "unknown camera model id 99"},
      {"cameras.bin", [](TModel& m) { m.cameras[1].model_id = -1; }, "unknown camera model id -1"},
      {"cameras.bin", [](TModel& m) { m.cameras[0].width = 0; }, "not positive"},
      {"cameras.bin", [](TModel& m) { m.cameras[0].height = std::uint64_t{1} << 40; }, "too large"},
      {"cameras.bin", [](TModel& m) { m.cameras[2].params[0] = 0; },
       "focal length is not positive"},
      {"cameras.bin", [](TModel& m) { m.cameras[1].params[1] = -1; },
       "focal length is not positive"},
      {"cameras.bin", [](TModel& m) { m.cameras[4].params[6] = std::nan(""); },
       "parameter 7 is not finite"},
      {"cameras.bin", [](TModel& m) { m.cameras[3].id = 7; }, "duplicate camera id 7"},
      {"images.bin", [](TModel& m) { m.images[2].camera = 1; }, "unknown camera id 1"},
      {"images.bin",
       [](TModel& m) {
         m.images[1].q = {0, 0, 0, 0};
       },
       "quaternion is zero"},
      {"images.bin", [](TModel& m) { m.images[1].q[2] = INFINITY; }, "quaternion is not finite"},
      {"images.bin", [](TModel& m) { m.images[1].t[2] = std::nan(""); },
       "translation is not finite"},
      {"images.bin", [](TModel& m) { m.images[3].id = 10; }, "duplicate image id 10"},
      {"images.bin", [](TModel& m) { m.images[3].name.clear(); }, "empty name"},
      {"images.bin", [](TModel& m) { std::get<1>(m.images[0].points2d[1]) = INFINITY; },
       "2D point y"},
      {"points3D.bin", [](TModel& m) { m.points[1].xyz[1] = -INFINITY; }, "not finite"},
      {"points3D.bin", [](TModel& m) { m.points[1].xyz[1] = 1e39; }, "out of float range"},
      {"points3D.bin", [](TModel& m) { m.points[0].error = std::nan(""); }, "reprojection error"},
      {"points3D.bin", [](TModel& m) { m.points[2].id = 1; }, "duplicate point id 1"},
      {"points3D.bin", [](TModel& m) { m.points[0].track[1].first = 11; }, "unknown image id 11"},
      {"points3D.bin", [](TModel& m) { m.points[0].track[1].second = 1; }, "which has 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    TModel m = sample_model();
    c.edit(m);
    write_binary(dir, m);
    const FileError e = expect_error(dir, c.file, c.what);
    EXPECT_TRUE(e.offset().has_value());
  }

  // Counts far beyond what the file holds are refused before anything is allocated.
  const TModel m = sample_model();
  const auto with_count = [](Bytes b, std::size_t at, std::uint64_t n) {
    std::memcpy(b.data() + at, &n, 8);
    return b;
  };
  const std::uint64_t huge = std::uint64_t{1} << 62;
  write_binary(dir, m);
  spit(dir / "cameras.bin", with_count(cameras_bin(m), 0, huge));
  EXPECT_EQ(expect_error(dir, "cameras.bin", "camera count").offset(), 0u);
  write_binary(dir, m);
  spit(dir / "images.bin", with_count(images_bin(m), 0, ~std::uint64_t{0}));
  expect_error(dir, "images.bin", "image count");
  // The 2D-point count of the first image: after id, pose, camera id and "c.png\0".
  write_binary(dir, m);
  const std::size_t points2d_at = 8 + 4 + 56 + 4 + 6;
  spit(dir / "images.bin", with_count(images_bin(m), points2d_at, huge));
  EXPECT_EQ(expect_error(dir, "images.bin", "2D point count").offset(), points2d_at);
  write_binary(dir, m);
  const std::size_t track_at = 8 + 8 + 24 + 3 + 8;
  spit(dir / "points3D.bin", with_count(points_bin(m), track_at, huge));
  EXPECT_EQ(expect_error(dir, "points3D.bin", "track length").offset(), track_at);
}

TEST(ColmapModel, RandomDamageGivesFileErrorOrModel) {
  // Whatever a damaged model holds, the reader either returns a model or throws FileError.
  const TModel m = sample_model();
  const fs::path dir = test::fresh_output_dir("colmap_model", "damage");
  const std::map<std::string, Bytes> files = {{"cameras.bin", cameras_bin(m)},
                                              {"images.bin", images_bin(m)},
                                              {"points3D.bin", points_bin(m)}};
  std::mt19937 rng(23);
  int rejected = 0, trials = 0;
  for (const auto& [name, good] : files) {
    write_binary(dir, m);
    for (int trial = 0; trial < 400; ++trial, ++trials) {
      Bytes bytes = good;
      for (int f = 0; f < 1 + trial % 3; ++f)
        bytes[rng() % bytes.size()] = static_cast<std::uint8_t>(rng());
      spit(dir / name, bytes);
      try {
        read_colmap_model(dir);
      } catch (const FileError&) {
        ++rejected;
      }
    }
  }
  EXPECT_GT(rejected, trials / 4);
}

Camera make_camera(CameraModel model, std::mt19937& rng, int index) {
  std::uniform_real_distribution<double> u(-1, 1);
  Camera c;
  c.model = model;
  c.name = "view_" + std::to_string(index) + ".png";
  c.width = 640 + index;
  c.height = 480 + 2 * index;
  c.fx = 500 + 100 * u(rng);
  c.fy = model == CameraModel::Pinhole || model == CameraModel::OpenCV ? 510 + 100 * u(rng) : c.fx;
  c.cx = 320 + u(rng) / 3;
  c.cy = 240 + u(rng) / 7;
  for (int k = 0; k < camera_model_distortion_count(model); ++k)
    c.distortion.push_back(0.1 * u(rng));
  c.rotation = Eigen::Quaterniond(
      Eigen::AngleAxisd(3 * u(rng), Eigen::Vector3d(u(rng), u(rng), 1).normalized()));
  c.translation = Eigen::Vector3d(u(rng), u(rng), 3 + u(rng)) * 1.7;
  return c;
}

TEST(ColmapModel, WriteTextRoundTrip) {
  std::mt19937 rng(5);
  CameraRigData rig;
  int i = 0;
  for (CameraModel model :
       {CameraModel::SimplePinhole, CameraModel::Pinhole, CameraModel::SimpleRadial,
        CameraModel::Radial, CameraModel::OpenCV, CameraModel::OpenCV})
    rig.cameras.push_back(make_camera(model, rng, i++));
  rig.cameras[1].fx = 1.0 / 3.0;
  rig.cameras[2].translation.x() = 1e-300;
  const fs::path dir = test::fresh_output_dir("colmap_model", "roundtrip") / "sparse" / "0";
  write_colmap_text(rig, dir);

  const std::string cameras = slurp(dir / "cameras.txt");
  EXPECT_EQ(cameras.rfind("# Camera list with one line of data per camera:\n"
                          "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                          "# Number of cameras: 6\n",
                          0),
            0u);
  EXPECT_NE(cameras.find("\n2 PINHOLE 641 482 0.3333333333333333 "), std::string::npos);
  EXPECT_EQ(slurp(dir / "images.txt").rfind("# Image list with two lines of data per image:\n", 0),
            0u);
  EXPECT_EQ(slurp(dir / "points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 0, mean track length: 0\n");

  const ColmapModel back = read_colmap_model(dir, "imgs");
  ASSERT_EQ(back.rig.cameras.size(), rig.cameras.size());
  EXPECT_EQ(back.points.rows(), 0);
  for (std::size_t k = 0; k < rig.cameras.size(); ++k) {
    SCOPED_TRACE(k);
    const Camera& a = rig.cameras[k];
    const Camera& b = back.rig.cameras[k];
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.image_path, (fs::path("imgs") / a.name).string());
    EXPECT_EQ(b.model, a.model);
    EXPECT_EQ(b.width, a.width);
    EXPECT_EQ(b.height, a.height);
    EXPECT_EQ(b.fx, a.fx);
    EXPECT_EQ(b.fy, a.fy);
    EXPECT_EQ(b.cx, a.cx);
    EXPECT_EQ(b.cy, a.cy);
    EXPECT_EQ(b.distortion, a.distortion);
    EXPECT_EQ(b.translation, a.translation);
    EXPECT_LT(b.rotation.angularDistance(a.rotation), 1e-15);
    const Eigen::Vector3d x(0.2, -0.1, 0.3);
    EXPECT_LT((b.project(x) - a.project(x)).norm(), 1e-9);
  }

  // Writing what was read gives the same files.
  const fs::path again = test::fresh_output_dir("colmap_model", "roundtrip_again");
  write_colmap_text(back.rig, again);
  EXPECT_EQ(slurp(again / "cameras.txt"), cameras);
  EXPECT_EQ(slurp(again / "images.txt"), slurp(dir / "images.txt"));

  // Empty rigs are models too.
  write_colmap_text(CameraRigData{}, again);
  EXPECT_TRUE(read_colmap_model(again).rig.cameras.empty());
}

TEST(ColmapModel, WriteRejectsUnrepresentableCameras) {
  std::mt19937 rng(9);
  const std::vector<std::pair<std::function<void(Camera&)>, const char*>> cases = {
      {[](Camera& c) {
         c.model = CameraModel::SimplePinhole, c.distortion.clear(), c.fy = c.fx + 1;
       },
       "fx != fy"},
      {[](Camera& c) { c.distortion.pop_back(); }, "needs 4 distortion coefficients"},
      {[](Camera& c) { c.width = 0; }, "not positive"},
      {[](Camera& c) { c.fy = -1; }, "focal length is not positive"},
      {[](Camera& c) { c.cx = std::nan(""); }, "not finite"},
      {[](Camera& c) { c.distortion[0] = INFINITY; }, "not finite"},
      {[](Camera& c) { c.rotation.coeffs().setZero(); }, "quaternion is zero"},
      {[](Camera& c) { c.translation.x() = std::nan(""); }, "translation is not finite"},
      {[](Camera& c) { c.name = "a\nb.png"; }, "control character"},
      {[](Camera& c) { c.name = " a.png"; }, "leading or trailing spaces"},
  };
  for (const auto& [edit, what] : cases) {
    SCOPED_TRACE(what);
    const fs::path dir = test::fresh_output_dir("colmap_model", "reject");
    CameraRigData rig;
    rig.cameras.push_back(make_camera(CameraModel::OpenCV, rng, 0));
    rig.cameras.push_back(make_camera(CameraModel::OpenCV, rng, 1));
    edit(rig.cameras[1]);
    try {
      write_colmap_text(rig, dir);
      ADD_FAILURE() << "accepted";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("camera 1"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(fs::is_empty(dir));
  }
  // Names fall back to the image file name, then to the index.
  CameraRigData rig;
  rig.cameras.push_back(make_camera(CameraModel::Pinhole, rng, 0));
  rig.cameras.push_back(make_camera(CameraModel::Pinhole, rng, 1));
  rig.cameras[0].name.clear();
  rig.cameras[0].image_path = "/x/y/shot.jpg";
  rig.cameras[1].name.clear();
  const fs::path dir = test::fresh_output_dir("colmap_model", "names");
  write_colmap_text(rig, dir);
  const ColmapModel back = read_colmap_model(dir);
  EXPECT_EQ(back.rig.cameras[0].name, "shot.jpg");
  EXPECT_EQ(back.rig.cameras[1].name, "camera_2");
}

}  // namespace
}  // namespace ss
