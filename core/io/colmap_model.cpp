#include "core/io/colmap_model.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>

namespace ss {

namespace fs = std::filesystem;

namespace {

// COLMAP's model ids, in the order of its CAMERA_MODEL_CASES; the names beyond OPENCV only serve
// error messages.
constexpr const char* kColmapModelNames[] = {"SIMPLE_PINHOLE",
                                             "PINHOLE",
                                             "SIMPLE_RADIAL",
                                             "RADIAL",
                                             "OPENCV",
                                             "OPENCV_FISHEYE",
                                             "FULL_OPENCV",
                                             "FOV",
                                             "SIMPLE_RADIAL_FISHEYE",
                                             "RADIAL_FISHEYE",
                                             "THIN_PRISM_FISHEYE",
                                             "RAD_TAN_THIN_PRISM_FISHEYE"};

std::optional<CameraModel> model_from_id(std::int64_t id) {
  switch (id) {
    case 0:
      return CameraModel::SimplePinhole;
    case 1:
      return CameraModel::Pinhole;
    case 2:
      return CameraModel::SimpleRadial;
    case 3:
      return CameraModel::Radial;
    case 4:
      return CameraModel::OpenCV;
    default:
      return std::nullopt;
  }
}

bool single_focal(CameraModel m) {
  return m == CameraModel::SimplePinhole || m == CameraModel::SimpleRadial ||
         m == CameraModel::Radial;
}

std::string unsupported_model_message(std::string_view name) {
  for (std::string_view known : kColmapModelNames)
    if (name == known)
      return "unsupported camera model " + std::string(name) +
             " (supported: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV)";
  return "unknown camera model " + quote_token(name);
}

struct Intrinsics {
  CameraModel model = CameraModel::Pinhole;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::vector<double> distortion;
};

// Validates a size read from a file; returns an error message or empty.
std::string check_size(std::uint64_t width, std::uint64_t height) {
  constexpr std::uint64_t kMax = static_cast<std::uint64_t>(std::numeric_limits<int>::max());
  if (width == 0 || height == 0)
    return "image size " + std::to_string(width) + "x" + std::to_string(height) +
           " is not positive";
  if (width > kMax || height > kMax)
    return "image size " + std::to_string(width) + "x" + std::to_string(height) + " is too large";
  return {};
}

// Fills the intrinsics from COLMAP's parameter list (its length is the model's count); returns
// an error message or empty.
std::string set_params(Intrinsics& in, std::span<const double> p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!std::isfinite(p[i])) return "camera parameter " + std::to_string(i + 1) + " is not finite";
  const bool one_focal = single_focal(in.model);
  const std::size_t first_dist = one_focal ? 3 : 4;
  in.fx = p[0];
  in.fy = one_focal ? p[0] : p[1];
  in.cx = p[one_focal ? 1 : 2];
  in.cy = p[one_focal ? 2 : 3];
  in.distortion.assign(p.begin() + static_cast<std::ptrdiff_t>(first_dist), p.end());
  if (!(in.fx > 0) || !(in.fy > 0)) return "focal length is not positive";
  return {};
}

std::vector<double> params_of(const Camera& c) {
  std::vector<double> p;
  if (single_focal(c.model))
    p = {c.fx, c.cx, c.cy};
  else
    p = {c.fx, c.fy, c.cx, c.cy};
  p.insert(p.end(), c.distortion.begin(), c.distortion.end());
  return p;
}

struct ImageRecord {
  std::uint32_t id = 0;
  Eigen::Quaterniond rotation;
  Eigen::Vector3d translation;
  std::uint32_t camera_id = 0;
  std::string name;
  std::uint64_t points2d = 0;
};

// Everything of a model as read, before it becomes a ColmapModel.
struct RawModel {
  std::unordered_map<std::uint32_t, Intrinsics> cameras;
  std::vector<ImageRecord> images;
  std::unordered_map<std::uint32_t, std::size_t> image_index;  // id -> position in images
  std::vector<std::array<float, 3>> points;
  std::vector<std::array<std::uint8_t, 3>> colors;
  std::unordered_set<std::uint64_t> point_ids;
};

// Returns an error message or empty; the quaternion is normalised on success. One already of
// unit length to rounding is kept bit for bit, so reading and writing a model again reproduces
// its numbers exactly.
std::string check_pose(Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  if (!q.coeffs().allFinite()) return "quaternion is not finite";
  if (!t.allFinite()) return "translation is not finite";
  const double n = q.norm();
  if (!(n > 1e-12)) return "quaternion is zero";
  if (std::abs(n - 1) > 1e-15) q.coeffs() /= n;
  return {};
}

// Returns an error message or empty.
std::string check_point(const double xyz[3], double error) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(xyz[i])) return "point coordinate is not finite";
    if (std::abs(xyz[i]) > std::numeric_limits<float>::max())
      return "point coordinate is out of float range";
  }
  if (!std::isfinite(error)) return "reprojection error is not finite";
  return {};
}

// ---------------------------------------------------------------------------------------------
// Text files

std::string_view trim(std::string_view s) {
  const auto ws = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!s.empty() && ws(s.front())) s.remove_prefix(1);
  while (!s.empty() && ws(s.back())) s.remove_suffix(1);
  return s;
}

class TextFile {
 public:
  explicit TextFile(const fs::path& path) : path_(path) {
    const std::vector<std::uint8_t> bytes = read_file_bytes(path);
    text_.assign(bytes.begin(), bytes.end());
  }

  // The next physical line (without its line break); false at the end of the file.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const TextLine l = text_line(text_, pos_);
    line = std::string_view(text_).substr(pos_, l.end - pos_);
    pos_ = l.next;
    ++line_;
    return true;
  }
  // The next line that is neither blank nor a comment, trimmed.
  bool next_data(std::string_view& line) {
    while (next(line)) {
      line = trim(line);
      if (!line.empty() && line.front() != '#') return true;
    }
    return false;
  }

  std::size_t line() const { return line_; }
  const fs::path& path() const { return path_; }

  [[noreturn]] void fail(const std::string& msg) const {
    throw FileError::at_line(path_, line_, msg);
  }

  double number(std::string_view tok, const char* what) const {
    if (tok.size() > 1 && tok.front() == '+' && tok[1] != '-') tok.remove_prefix(1);
    double v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    const bool whole = r.ptr == tok.data() + tok.size();  // a token with more after the number
                                                          // is not a number, in range or not
    if (r.ec != std::errc() || !whole)
      fail(std::string(what) + " " +
           number_problem(tok, whole ? r.ec : std::errc::invalid_argument));
    if (!std::isfinite(v)) fail(std::string(what) + " is not finite");
    return v;
  }

  std::int64_t integer(std::string_view tok, const char* what, std::int64_t lo,
                       std::int64_t hi) const {
    std::int64_t v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail(std::string(what) + " " + quote_token(tok) + " is not an integer in [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    if (v < lo || v > hi)
      fail(std::string(what) + " " + std::to_string(v) + " is out of range [" + std::to_string(lo) +
           ", " + std::to_string(hi) + "]");
    return v;
  }

  std::uint64_t unsigned_integer(std::string_view tok, const char* what) const {
    std::uint64_t v = 0;
    const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (r.ec != std::errc() || r.ptr != tok.data() + tok.size())
      fail(std::string(what) + " " + quote_token(tok) + " is not an unsigned integer");
    return v;
  }

 private:
  fs::path path_;
  std::string text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 0;
};

constexpr std::int64_t kU32Max = std::numeric_limits<std::uint32_t>::max();
constexpr std::int64_t kI64Max = std::numeric_limits<std::int64_t>::max();

void read_cameras_text(const fs::path& path, RawModel& m) {
  TextFile f(path);
  std::string_view line;
  while (f.next_data(line)) {
    const std::vector<std::string_view> tok = split_words(line);
    if (tok.size() < 4) f.fail("expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]");
    const auto id = static_cast<std::uint32_t>(f.integer(tok[0], "camera id", 0, kU32Max));
    const std::optional<CameraModel> model = camera_model_from_name(tok[1]);
    if (!model) f.fail(unsupported_model_message(tok[1]));
    const std::uint64_t w = f.unsigned_integer(tok[2], "width");
    const std::uint64_t h = f.unsigned_integer(tok[3], "height");
    if (std::string e = check_size(w, h); !e.empty()) f.fail(e);
    const auto n = static_cast<std::size_t>(camera_model_param_count(*model));
    if (tok.size() - 4 != n)
      f.fail(std::string(camera_model_name(*model)) + " takes " + std::to_string(n) +
             " parameters, the line has " + std::to_string(tok.size() - 4));
    std::vector<double> params;
    for (std::size_t i = 0; i < n; ++i) params.push_back(f.number(tok[4 + i], "camera parameter"));
    Intrinsics in;
    in.model = *model;
    in.width = static_cast<int>(w);
    in.height = static_cast<int>(h);
    if (std::string e = set_params(in, params); !e.empty()) f.fail(e);
    if (!m.cameras.emplace(id, std::move(in)).second)
      f.fail("duplicate camera id " + std::to_string(id));
  }
}

void read_images_text(const fs::path& path, RawModel& m) {
  TextFile f(path);
  std::string_view line;
  while (f.next_data(line)) {
    const std::vector<std::string_view> tok = split_words(line);
    if (tok.size() < 10) f.fail("expected IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME");
    ImageRecord im;
    im.id = static_cast<std::uint32_t>(f.integer(tok[0], "image id", 0, kU32Max));
    double q[4], t[3];
    for (int i = 0; i < 4; ++i) q[i] = f.number(tok[1 + i], "quaternion component");
    for (int i = 0; i < 3; ++i) t[i] = f.number(tok[5 + i], "translation component");
    im.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    im.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    if (std::string e = check_pose(im.rotation, im.translation); !e.empty()) f.fail(e);
    im.camera_id = static_cast<std::uint32_t>(f.integer(tok[8], "camera id", 0, kU32Max));
    if (!m.cameras.count(im.camera_id))
      f.fail("image " + std::to_string(im.id) + " refers to unknown camera id " +
             std::to_string(im.camera_id));
    // NAME is the rest of the line, so names with spaces survive.
    im.name = std::string(trim(line.substr(static_cast<std::size_t>(tok[9].data() - line.data()))));
    if (m.image_index.count(im.id)) f.fail("duplicate image id " + std::to_string(im.id));

    // The 2D points are on the very next line, which may be empty (or missing at the end).
    std::string_view points;
    if (f.next(points)) {
      const std::vector<std::string_view> p = split_words(trim(points));
      if (p.size() % 3 != 0)
        f.fail("POINTS2D line has " + std::to_string(p.size()) +
               " values, not (X, Y, POINT3D_ID) triples; every image line must be followed by "
               "its own, possibly empty, 2D-point line");
      for (std::size_t i = 0; i < p.size(); i += 3) {
        f.number(p[i], "2D point x");
        f.number(p[i + 1], "2D point y");
        f.integer(p[i + 2], "POINT3D_ID", -1, kI64Max);
      }
      im.points2d = p.size() / 3;
    }
    m.image_index.emplace(im.id, m.images.size());
    m.images.push_back(std::move(im));
  }
}

// Returns an error message or empty.
std::string check_track(const RawModel& m, std::uint64_t image_id, std::uint64_t point2d) {
  const auto it = m.image_index.find(static_cast<std::uint32_t>(image_id));
  if (image_id > static_cast<std::uint64_t>(kU32Max) || it == m.image_index.end())
    return "track refers to unknown image id " + std::to_string(image_id);
  if (point2d >= m.images[it->second].points2d)
    return "track refers to 2D point " + std::to_string(point2d) + " of image " +
           std::to_string(image_id) + ", which has " +
           std::to_string(m.images[it->second].points2d);
  return {};
}

void read_points_text(const fs::path& path, RawModel& m) {
  TextFile f(path);
  std::string_view line;
  while (f.next_data(line)) {
    const std::vector<std::string_view> tok = split_words(line);
    if (tok.size() < 8 || (tok.size() - 8) % 2 != 0)
      f.fail("expected POINT3D_ID X Y Z R G B ERROR then (IMAGE_ID, POINT2D_IDX) pairs");
    const std::uint64_t id = f.unsigned_integer(tok[0], "point id");
    double xyz[3];
    for (int i = 0; i < 3; ++i) xyz[i] = f.number(tok[1 + i], "point coordinate");
    std::array<std::uint8_t, 3> rgb;
    for (int i = 0; i < 3; ++i)
      rgb[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(
          f.integer(tok[4 + static_cast<std::size_t>(i)], "colour", 0, 255));
    const double error = f.number(tok[7], "reprojection error");
    if (std::string e = check_point(xyz, error); !e.empty()) f.fail(e);
    for (std::size_t i = 8; i < tok.size(); i += 2) {
      const auto image =
          static_cast<std::uint64_t>(f.integer(tok[i], "track image id", 0, kU32Max));
      const auto p2d =
          static_cast<std::uint64_t>(f.integer(tok[i + 1], "track 2D point index", 0, kU32Max));
      if (std::string e = check_track(m, image, p2d); !e.empty()) f.fail(e);
    }
    if (!m.point_ids.insert(id).second) f.fail("duplicate point id " + std::to_string(id));
    m.points.push_back(
        {static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2])});
    m.colors.push_back(rgb);
  }
}

// ---------------------------------------------------------------------------------------------
// Binary files (little-endian, as COLMAP writes them)

class BinaryFile {
 public:
  explicit BinaryFile(const fs::path& path) : path_(path), bytes_(read_file_bytes(path)) {}

  std::uint64_t offset() const { return pos_; }
  std::uint64_t remaining() const { return bytes_.size() - pos_; }

  [[noreturn]] void fail_at(std::uint64_t at, const std::string& msg) const {
    throw FileError::at_offset(path_, at, msg);
  }

  template <class T>
  T get(const char* what) {
    static_assert(std::endian::native == std::endian::little);
    if (remaining() < sizeof(T))
      fail_at(pos_, std::string("truncated: ") + what + " needs " + std::to_string(sizeof(T)) +
                        " bytes, " + std::to_string(remaining()) + " left");
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }

  double finite(const char* what) {
    const std::uint64_t at = pos_;
    const double v = get<double>(what);
    if (!std::isfinite(v)) fail_at(at, std::string(what) + " is not finite");
    return v;
  }

  // A record count, checked against the bytes left before anything is allocated for it.
  std::uint64_t count(const char* what, std::uint64_t min_record_bytes) {
    const std::uint64_t at = pos_;
    const std::uint64_t n = get<std::uint64_t>(what);
    if (n > remaining() / min_record_bytes)
      fail_at(at, std::string(what) + " " + std::to_string(n) + " needs at least " +
                      (n > std::numeric_limits<std::uint64_t>::max() / min_record_bytes
                           ? std::string("more")
                           : std::to_string(n * min_record_bytes)) +
                      " bytes, the file has " + std::to_string(remaining()) + " left");
    return n;
  }

  std::string c_string(const char* what) {
    const std::uint8_t* begin = bytes_.data() + pos_;
    const void* nul = std::memchr(begin, 0, remaining());
    if (!nul) fail_at(pos_, std::string("truncated: ") + what + " has no terminating NUL");
    const auto len = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - begin);
    std::string s(reinterpret_cast<const char*>(begin), len);
    pos_ += len + 1;
    return s;
  }

  void expect_end() const {
    if (remaining() != 0)
      fail_at(pos_, std::to_string(remaining()) + " unexpected bytes after the last record");
  }

 private:
  fs::path path_;
  std::vector<std::uint8_t> bytes_;
  std::uint64_t pos_ = 0;
};

void read_cameras_binary(const fs::path& path, RawModel& m) {
  BinaryFile f(path);
  // id, model, width, height and at least three parameters.
  const std::uint64_t n = f.count("camera count", 4 + 4 + 8 + 8 + 3 * 8);
  for (std::uint64_t c = 0; c < n; ++c) {
    const std::uint64_t at = f.offset();
    const auto id = f.get<std::uint32_t>("camera id");
    const std::uint64_t model_at = f.offset();
    const auto model_id = f.get<std::int32_t>("camera model");
    const std::optional<CameraModel> model = model_from_id(model_id);
    if (!model) {
      const std::size_t known = std::size(kColmapModelNames);
      f.fail_at(model_at, model_id >= 0 && static_cast<std::size_t>(model_id) < known
                              ? unsupported_model_message(kColmapModelNames[model_id]) +
                                    " (model id " + std::to_string(model_id) + ")"
                              : "unknown camera model id " + std::to_string(model_id));
    }
    const std::uint64_t size_at = f.offset();
    const auto w = f.get<std::uint64_t>("width");
    const auto h = f.get<std::uint64_t>("height");
    if (std::string e = check_size(w, h); !e.empty()) f.fail_at(size_at, e);
    const std::uint64_t params_at = f.offset();
    std::vector<double> params(static_cast<std::size_t>(camera_model_param_count(*model)));
    for (double& p : params) p = f.get<double>("camera parameter");
    Intrinsics in;
    in.model = *model;
    in.width = static_cast<int>(w);
    in.height = static_cast<int>(h);
    if (std::string e = set_params(in, params); !e.empty()) f.fail_at(params_at, e);
    if (!m.cameras.emplace(id, std::move(in)).second)
      f.fail_at(at, "duplicate camera id " + std::to_string(id));
  }
  f.expect_end();
}

void read_images_binary(const fs::path& path, RawModel& m) {
  BinaryFile f(path);
  // id, pose, camera id, a one-character name with its NUL and the 2D-point count.
  const std::uint64_t n = f.count("image count", 4 + 7 * 8 + 4 + 2 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = f.offset();
    ImageRecord im;
    im.id = f.get<std::uint32_t>("image id");
    const std::uint64_t pose_at = f.offset();
    double q[4], t[3];
    for (double& v : q) v = f.get<double>("quaternion");
    for (double& v : t) v = f.get<double>("translation");
    im.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    im.translation = Eigen::Vector3d(t[0], t[1], t[2]);
    if (std::string e = check_pose(im.rotation, im.translation); !e.empty())
      f.fail_at(pose_at, "image " + std::to_string(im.id) + ": " + e);
    const std::uint64_t camera_at = f.offset();
    im.camera_id = f.get<std::uint32_t>("camera id");
    if (!m.cameras.count(im.camera_id))
      f.fail_at(camera_at, "image " + std::to_string(im.id) + " refers to unknown camera id " +
                               std::to_string(im.camera_id));
    const std::uint64_t name_at = f.offset();
    im.name = f.c_string("image name");
    if (im.name.empty())
      f.fail_at(name_at, "image " + std::to_string(im.id) + " has an empty name");
    im.points2d = f.count("2D point count", 8 + 8 + 8);
    for (std::uint64_t p = 0; p < im.points2d; ++p) {
      f.finite("2D point x");
      f.finite("2D point y");
      f.get<std::int64_t>("POINT3D_ID");
    }
    if (m.image_index.count(im.id)) f.fail_at(at, "duplicate image id " + std::to_string(im.id));
    m.image_index.emplace(im.id, m.images.size());
    m.images.push_back(std::move(im));
  }
  f.expect_end();
}

void read_points_binary(const fs::path& path, RawModel& m) {
  BinaryFile f(path);
  const std::uint64_t n = f.count("point count", 8 + 3 * 8 + 3 + 8 + 8);
  m.points.reserve(static_cast<std::size_t>(n));
  m.colors.reserve(static_cast<std::size_t>(n));
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t at = f.offset();
    const auto id = f.get<std::uint64_t>("point id");
    double xyz[3];
    for (double& v : xyz) v = f.get<double>("point coordinate");
    std::array<std::uint8_t, 3> rgb;
    for (auto& c : rgb) c = f.get<std::uint8_t>("colour");
    const double error = f.get<double>("reprojection error");
    if (std::string e = check_point(xyz, error); !e.empty()) f.fail_at(at + 8, e);
    const std::uint64_t track = f.count("track length", 4 + 4);
    for (std::uint64_t k = 0; k < track; ++k) {
      const std::uint64_t track_at = f.offset();
      const auto image = f.get<std::uint32_t>("track image id");
      const auto p2d = f.get<std::uint32_t>("track 2D point index");
      if (std::string e = check_track(m, image, p2d); !e.empty()) f.fail_at(track_at, e);
    }
    if (!m.point_ids.insert(id).second) f.fail_at(at, "duplicate point id " + std::to_string(id));
    m.points.push_back(
        {static_cast<float>(xyz[0]), static_cast<float>(xyz[1]), static_cast<float>(xyz[2])});
    m.colors.push_back(rgb);
  }
  f.expect_end();
}

struct ModelFiles {
  fs::path cameras, images, points;
  bool binary = false;
};

ModelFiles locate(const fs::path& model) {
  std::error_code ec;
  const auto is_file = [&](const fs::path& p) { return fs::is_regular_file(p, ec); };
  fs::path folder;
  bool binary = false;
  if (fs::is_directory(model, ec)) {
    folder = model;
    if (is_file(folder / "cameras.bin") && is_file(folder / "images.bin"))
      binary = true;
    else if (!(is_file(folder / "cameras.txt") && is_file(folder / "images.txt")))
      throw FileError(model,
                      "no COLMAP model here: needs cameras.bin and images.bin, or cameras.txt and "
                      "images.txt");
  } else if (fs::exists(model, ec)) {
    const std::string stem = model.stem().string(), ext = model.extension().string();
    if ((stem != "cameras" && stem != "images" && stem != "points3D") ||
        (ext != ".bin" && ext != ".txt"))
      throw FileError(model, "not a COLMAP model file (cameras, images or points3D .bin/.txt)");
    folder = model.parent_path();
    binary = ext == ".bin";
  } else {
    throw FileError(model, "no such file or folder");
  }
  const char* ext = binary ? ".bin" : ".txt";
  ModelFiles files;
  files.binary = binary;
  files.cameras = folder / (std::string("cameras") + ext);
  files.images = folder / (std::string("images") + ext);
  files.points = folder / (std::string("points3D") + ext);
  return files;
}

// ---------------------------------------------------------------------------------------------
// Writing

std::string format_double(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string image_name(const Camera& c, std::size_t index) {
  if (!c.name.empty()) return c.name;
  if (!c.image_path.empty()) return fs::path(c.image_path).filename().string();
  return "camera_" + std::to_string(index + 1);
}

// Returns an error message or empty.
std::string check_intrinsics(const Camera& c) {
  if (!camera_model_from_name(camera_model_name(c.model))) return "invalid camera model";
  if (c.width <= 0 || c.height <= 0)
    return "image size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
           " is not positive";
  if (!std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
    return "intrinsics are not finite";
  if (!(c.fx > 0) || !(c.fy > 0)) return "focal length is not positive";
  const auto want = static_cast<std::size_t>(camera_model_distortion_count(c.model));
  if (c.distortion.size() != want)
    return std::string(camera_model_name(c.model)) + " needs " + std::to_string(want) +
           " distortion coefficients, the camera has " + std::to_string(c.distortion.size());
  for (double d : c.distortion)
    if (!std::isfinite(d)) return "distortion coefficient is not finite";
  if (single_focal(c.model) && c.fx != c.fy)
    return std::string(camera_model_name(c.model)) + " has one focal length but fx != fy";
  return {};
}

std::string check_name(const std::string& name) {
  for (char ch : name)
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
      return "image name contains a control character";
  if (trim(name) != name) return "image name has leading or trailing spaces";
  return {};
}

}  // namespace

ColmapModel read_colmap_model(const fs::path& model, const fs::path& images_dir) {
  const ModelFiles files = locate(model);
  RawModel raw;
  std::error_code ec;
  if (files.binary) {
    read_cameras_binary(files.cameras, raw);
    read_images_binary(files.images, raw);
    if (fs::exists(files.points, ec)) read_points_binary(files.points, raw);
  } else {
    read_cameras_text(files.cameras, raw);
    read_images_text(files.images, raw);
    if (fs::exists(files.points, ec)) read_points_text(files.points, raw);
  }

  std::sort(raw.images.begin(), raw.images.end(),
            [](const ImageRecord& a, const ImageRecord& b) { return a.id < b.id; });
  ColmapModel out;
  out.rig.cameras.reserve(raw.images.size());
  for (const ImageRecord& im : raw.images) {
    const Intrinsics& in = raw.cameras.at(im.camera_id);
    Camera c;
    c.name = im.name;
    c.model = in.model;
    c.width = in.width;
    c.height = in.height;
    c.fx = in.fx;
    c.fy = in.fy;
    c.cx = in.cx;
    c.cy = in.cy;
    c.distortion = in.distortion;
    c.rotation = im.rotation;
    c.translation = im.translation;
    if (!images_dir.empty()) c.image_path = (images_dir / im.name).string();
    out.rig.cameras.push_back(std::move(c));
  }
  out.points.resize(static_cast<Eigen::Index>(raw.points.size()), 3);
  for (std::size_t i = 0; i < raw.points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      out.points(static_cast<Eigen::Index>(i), k) = raw.points[i][static_cast<std::size_t>(k)];
  out.colors = std::move(raw.colors);
  return out;
}

void write_colmap_text(const CameraRigData& rig, const fs::path& folder) {
  const fs::path cameras_path = folder / "cameras.txt", images_path = folder / "images.txt",
                 points_path = folder / "points3D.txt";
  std::string cameras =
      "# Camera list with one line of data per camera:\n"
      "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      "# Number of cameras: " +
      std::to_string(rig.cameras.size()) + "\n";
  std::string images =
      "# Image list with two lines of data per image:\n"
      "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
      "# Number of images: " +
      std::to_string(rig.cameras.size()) + ", mean observations per image: 0\n";
  const std::string points =
      "# 3D point list with one line of data per point:\n"
      "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
      "# Number of points: 0, mean track length: 0\n";

  for (std::size_t i = 0; i < rig.cameras.size(); ++i) {
    const Camera& c = rig.cameras[i];
    const std::string id = std::to_string(i + 1);
    const std::string name = image_name(c, i);
    const std::string which = "camera " + std::to_string(i) + " (" + quote_token(name) + "): ";
    if (std::string e = check_intrinsics(c); !e.empty()) throw FileError(cameras_path, which + e);
    if (std::string e = check_name(name); !e.empty()) throw FileError(images_path, which + e);
    Eigen::Quaterniond q = c.rotation;
    if (std::string e = check_pose(q, c.translation); !e.empty())
      throw FileError(images_path, which + e);

    cameras += id + " " + camera_model_name(c.model) + " " + std::to_string(c.width) + " " +
               std::to_string(c.height);
    for (double p : params_of(c)) cameras.append(" ").append(format_double(p));
    cameras += "\n";

    images += id;
    for (double v :
         {q.w(), q.x(), q.y(), q.z(), c.translation.x(), c.translation.y(), c.translation.z()})
      images.append(" ").append(format_double(v));
    images.append(" ").append(id).append(" ").append(name).append("\n\n");
  }

  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw FileError(folder, "cannot create folder: " + ec.message());
  write_file_atomic(points_path, points);
  write_file_atomic(cameras_path, cameras);
  write_file_atomic(images_path, images);
}

}  // namespace ss
