#include "core/scan/tof_capture_io.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/json_error.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/png_image.hpp"
#include "core/io/text_words.hpp"

#include <tbb/parallel_for.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>
#include <set>
#include <system_error>

namespace ss::scan {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kCaptureFile = "capture.json";
constexpr const char* kIntrinsicsFile = "intrinsics.json";
constexpr const char* kTruthDir = "truth";
constexpr const char* kSurfaceFile = "surface.ply";
constexpr const char* kPosesFile = "poses.json";
constexpr int kMaxFrames = 100000;

// Why a view folder name cannot be used, or empty when it can: names are plain folder names,
// distinct from the truth folder, so a capture cannot write outside its directory.
std::string bad_view_name(const std::string& name) {
  if (name.empty()) return "a view has an empty name";
  if (name == "." || name == ".." || name == kTruthDir)
    return "view name " + quote_token(name) + " is reserved";
  if (name.find_first_of("/\\") != std::string::npos || name.find('\0') != std::string::npos)
    return "view name " + quote_token(name) + " is not a plain folder name";
  return {};
}

// Why intrinsics cannot be used, or empty when they can.
std::string bad_intrinsics(const TofIntrinsics& k) {
  if (k.width < 1 || k.height < 1 || k.width > kMaxPngSide || k.height > kMaxPngSide)
    return "image size " + std::to_string(k.width) + "x" + std::to_string(k.height) +
           " is outside 1x1.." + std::to_string(kMaxPngSide) + "x" + std::to_string(kMaxPngSide);
  if (!std::isfinite(k.fx) || !std::isfinite(k.fy) || !(k.fx > 0) || !(k.fy > 0))
    return "focal lengths must be finite and positive (fx " + std::to_string(k.fx) + ", fy " +
           std::to_string(k.fy) + ")";
  if (!std::isfinite(k.cx) || !std::isfinite(k.cy) || k.cx < 0 || k.cy < 0)
    return "principal point must be finite and non-negative (cx " + std::to_string(k.cx) + ", cy " +
           std::to_string(k.cy) + ")";
  return {};
}

std::string size_text(int w, int h) {
  return std::to_string(w) + "x" + std::to_string(h);
}

// Runs body(i) for i in [0, n) in parallel; rethrows the exception of the lowest failing i, so
// the error reported does not depend on scheduling.
template <class Body>
void for_each_frame(int n, const Body& body) {
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  tbb::parallel_for(0, n, [&](int i) {
    try {
      body(i);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

json parse_json_file(const fs::path& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_json_text(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

double number_field(const json& object, const char* key, const fs::path& path) {
  const auto it = object.find(key);
  if (it == object.end()) throw FileError(path, std::string("missing \"") + key + "\"");
  if (!it->is_number()) throw FileError(path, std::string("\"") + key + "\" is not a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw FileError(path, std::string("\"") + key + "\" is not finite");
  return v;
}

int int_field(const json& object, const char* key, const fs::path& path) {
  const auto it = object.find(key);
  if (it == object.end()) throw FileError(path, std::string("missing \"") + key + "\"");
  if (!it->is_number_integer())
    throw FileError(path, std::string("\"") + key + "\" is not a whole number");
  const auto v = it->get<std::int64_t>();
  if (v < -1'000'000'000 || v > 1'000'000'000)
    throw FileError(path, std::string("\"") + key + "\" is out of range");
  return static_cast<int>(v);
}

TofIntrinsics read_intrinsics(const fs::path& path) {
  const json j = parse_json_file(path);
  if (!j.is_object()) throw FileError(path, "expected a JSON object");
  TofIntrinsics k;
  k.width = int_field(j, "width", path);
  k.height = int_field(j, "height", path);
  k.fx = number_field(j, "fx", path);
  k.fy = number_field(j, "fy", path);
  k.cx = number_field(j, "cx", path);
  k.cy = number_field(j, "cy", path);
  if (const std::string bad = bad_intrinsics(k); !bad.empty()) throw FileError(path, bad);
  return k;
}

void write_frame(const fs::path& view_dir, const TofView& view, int f) {
  const TofIntrinsics& k = view.intrinsics;
  const TofFrame& frame = view.frames[static_cast<std::size_t>(f)];
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  const fs::path depth_path = view_dir / tof_frame_file_name("depth", f);
  const fs::path amplitude_path = view_dir / tof_frame_file_name("amplitude", f);
  if (frame.depth_m.size() != n)
    throw FileError(depth_path, "frame " + std::to_string(f) + " has " +
                                    std::to_string(frame.depth_m.size()) + " depth values, " +
                                    size_text(k.width, k.height) + " intrinsics need " +
                                    std::to_string(n));
  if (frame.amplitude.size() != n)
    throw FileError(amplitude_path, "frame " + std::to_string(f) + " has " +
                                        std::to_string(frame.amplitude.size()) +
                                        " amplitude values, " + size_text(k.width, k.height) +
                                        " intrinsics need " + std::to_string(n));
  Image16 depth{k.width, k.height, 1, std::vector<std::uint16_t>(n)};
  Image16 amplitude{k.width, k.height, 1, std::vector<std::uint16_t>(n)};
  for (std::size_t p = 0; p < n; ++p) {
    const float d = frame.depth_m[p];
    if (!std::isfinite(d) || d < 0 || d > 65.535f)
      throw FileError(depth_path, "depth " + std::to_string(d) + " at pixel (" +
                                      std::to_string(p % k.width) + ", " +
                                      std::to_string(p / k.width) +
                                      ") is not in 0..65.535 m (use 0 for no return)");
    const float a = frame.amplitude[p];
    if (!std::isfinite(a) || a < 0 || a > 1)
      throw FileError(amplitude_path, "amplitude " + std::to_string(a) + " at pixel (" +
                                          std::to_string(p % k.width) + ", " +
                                          std::to_string(p / k.width) + ") is not in [0, 1]");
    depth.pixels[p] = static_cast<std::uint16_t>(std::lround(d * 1000.0));
    amplitude.pixels[p] = static_cast<std::uint16_t>(std::lround(a * 65535.0));
  }
  write_png(depth_path, depth);
  write_png(amplitude_path, amplitude);
}

// Index of a frame file name "<kind>_NNNN.png", or -1.
int frame_index(const std::string& name, const std::string& kind) {
  const std::string prefix = kind + "_";
  if (name.size() != prefix.size() + 8 || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - 4, 4, ".png") != 0)
    return -1;
  int v = 0;
  for (std::size_t i = prefix.size(); i < prefix.size() + 4; ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
    v = v * 10 + (name[i] - '0');
  }
  return v;
}

void remove_old_frames(const fs::path& view_dir) {
  std::error_code ec;
  std::vector<fs::path> old;
  for (const auto& entry : fs::directory_iterator(view_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (frame_index(name, "depth") >= 0 || frame_index(name, "amplitude") >= 0)
      old.push_back(entry.path());
  }
  if (ec) throw FileError(view_dir, "cannot list the folder: " + ec.message());
  for (const fs::path& p : old)
    if (!fs::remove(p, ec) && ec)
      throw FileError(p, "cannot remove the previous capture's frame: " + ec.message());
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw FileError(dir, "cannot create the folder" + (ec ? ": " + ec.message() : std::string()));
}

json matrix_json(const Eigen::Matrix4d& m) {
  json rows = json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Eigen::Isometry3d read_pose(const json& rows, const fs::path& path, const std::string& view) {
  const std::string where = "world_to_camera of " + view;
  if (!rows.is_array() || rows.size() != 4) throw FileError(path, where + " is not 4 rows");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const json& row = rows[static_cast<std::size_t>(r)];
    if (!row.is_array() || row.size() != 4)
      throw FileError(path, where + ": row " + std::to_string(r) + " is not 4 numbers");
    for (int c = 0; c < 4; ++c) {
      const json& x = row[static_cast<std::size_t>(c)];
      if (!x.is_number() || !std::isfinite(x.get<double>()))
        throw FileError(path, where + ": entry (" + std::to_string(r) + ", " + std::to_string(c) +
                                  ") is not a finite number");
      m(r, c) = x.get<double>();
    }
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9 ||
      (rot.transpose() * rot - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rot.determinant() < 0)
    throw FileError(path, where + " is not a rigid transform (rotation and translation)");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.matrix() = m;
  return pose;
}

// A one-channel PNG; FileError naming `what` otherwise.
Image16 read_grey_png16(const fs::path& path, const std::string& what) {
  Image16 image = read_png16(path);
  if (image.channels != 1)
    throw FileError(path, what + " must be a grey PNG, the file has " +
                              std::to_string(image.channels) + " channels");
  return image;
}

TofFrame read_frame(const fs::path& view_dir, const TofIntrinsics& k, int f) {
  const fs::path depth_path = view_dir / tof_frame_file_name("depth", f);
  const fs::path amplitude_path = view_dir / tof_frame_file_name("amplitude", f);
  const int bits = png_bit_depth(depth_path);
  if (bits != 16)
    throw FileError(depth_path, "depth must be a 16-bit PNG (millimetres), the file has " +
                                    std::to_string(bits) + "-bit samples");
  const Image16 depth = read_grey_png16(depth_path, "depth");
  if (depth.width != k.width || depth.height != k.height)
    throw FileError(depth_path, "is " + size_text(depth.width, depth.height) + " but the view's " +
                                    kIntrinsicsFile + " says " + size_text(k.width, k.height));
  const Image16 amplitude = read_grey_png16(amplitude_path, "amplitude");
  if (amplitude.width != depth.width || amplitude.height != depth.height)
    throw FileError(amplitude_path, "is " + size_text(amplitude.width, amplitude.height) + " but " +
                                        depth_path.filename().string() + " is " +
                                        size_text(depth.width, depth.height));
  TofFrame frame;
  const std::size_t n = depth.pixels.size();
  frame.depth_m.resize(n);
  frame.amplitude.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    frame.depth_m[p] = static_cast<float>(depth.pixels[p] * 0.001);
    frame.amplitude[p] = static_cast<float>(amplitude.pixels[p] / 65535.0);
  }
  return frame;
}

// The number of frames of a view folder without a count in capture.json: consecutive pairs
// from 0000; anything after a gap, or a depth without its amplitude, is an error.
int count_frames(const fs::path& view_dir) {
  std::set<int> depth, amplitude;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(view_dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (const int i = frame_index(name, "depth"); i >= 0) depth.insert(i);
    if (const int i = frame_index(name, "amplitude"); i >= 0) amplitude.insert(i);
  }
  if (ec) throw FileError(view_dir, "cannot list the folder: " + ec.message());
  int n = 0;
  while (depth.count(n)) ++n;
  if (n == 0) throw FileError(view_dir / tof_frame_file_name("depth", 0), "missing (no frames)");
  for (int i : depth)
    if (i >= n)
      throw FileError(view_dir / tof_frame_file_name("depth", n),
                      "missing (frames are numbered without gaps, but " +
                          tof_frame_file_name("depth", i) + " exists)");
  for (int i = 0; i < n; ++i)
    if (!amplitude.count(i))
      throw FileError(view_dir / tof_frame_file_name("amplitude", i),
                      "missing (" + tof_frame_file_name("depth", i) + " has no amplitude)");
  return n;
}

}  // namespace

std::string tof_frame_file_name(const std::string& kind, int frame) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%04d.png", kind.c_str(), frame);
  return name;
}

void write_tof_capture(const TofCapture& capture, const fs::path& dir) {
  const fs::path capture_path = dir / kCaptureFile;
  if (capture.views.empty()) throw FileError(capture_path, "the capture has no views");
  std::set<std::string> names;
  for (const TofView& view : capture.views) {
    if (const std::string bad = bad_view_name(view.name); !bad.empty())
      throw FileError(capture_path, bad);
    if (!names.insert(view.name).second)
      throw FileError(capture_path, "view name " + quote_token(view.name) + " is used twice");
    const fs::path intrinsics_path = dir / view.name / kIntrinsicsFile;
    if (const std::string bad = bad_intrinsics(view.intrinsics); !bad.empty())
      throw FileError(intrinsics_path, bad);
    if (view.frames.empty()) throw FileError(dir / view.name, "the view has no frames");
    if (view.frames.size() > static_cast<std::size_t>(kMaxFrames))
      throw FileError(dir / view.name, "more than " + std::to_string(kMaxFrames) + " frames");
  }
  if (capture.truth && capture.truth->world_to_camera.size() != capture.views.size())
    throw FileError(dir / kTruthDir / kPosesFile,
                    std::to_string(capture.truth->world_to_camera.size()) + " truth poses for " +
                        std::to_string(capture.views.size()) + " views");

  make_dir(dir);
  // Until the new capture.json is written the folder is not a capture.
  std::error_code ec;
  if (fs::exists(capture_path, ec) && !fs::remove(capture_path, ec))
    throw FileError(capture_path, "cannot remove the previous capture's file: " + ec.message());

  json view_names = json::array(), frame_counts = json::array();
  for (const TofView& view : capture.views) {
    const fs::path view_dir = dir / view.name;
    make_dir(view_dir);
    remove_old_frames(view_dir);
    const TofIntrinsics& k = view.intrinsics;
    const json intrinsics = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                             {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
    write_file_atomic(view_dir / kIntrinsicsFile, intrinsics.dump(2) + "\n");
    for_each_frame(static_cast<int>(view.frames.size()),
                   [&](int f) { write_frame(view_dir, view, f); });
    view_names.push_back(view.name);
    frame_counts.push_back(view.frames.size());
  }

  const fs::path truth_dir = dir / kTruthDir;
  if (capture.truth) {
    make_dir(truth_dir);
    write_mesh_file(truth_dir / kSurfaceFile, capture.truth->surface);
    json poses = json::array();
    for (std::size_t v = 0; v < capture.views.size(); ++v)
      poses.push_back(
          {{"name", capture.views[v].name},
           {"world_to_camera", matrix_json(capture.truth->world_to_camera[v].matrix())}});
    const json doc = {{"convention",
                       "x_camera = world_to_camera * x_world at the view's first frame; metres; "
                       "camera x right, y down, z forward"},
                      {"views", poses}};
    write_file_atomic(truth_dir / kPosesFile, doc.dump(2) + "\n");
  } else {
    // A truth left by an earlier capture in this folder would be read as this one's.
    for (const char* name : {kSurfaceFile, kPosesFile})
      if (fs::exists(truth_dir / name, ec) && !fs::remove(truth_dir / name, ec))
        throw FileError(truth_dir / name, "cannot remove the previous truth: " + ec.message());
    fs::remove(truth_dir, ec);  // only when empty
  }

  const json meta = {{"format", kTofCaptureFormat},
                     {"version", kTofCaptureVersion},
                     {"views", view_names},
                     {"frames", frame_counts}};
  write_file_atomic(capture_path, meta.dump(2) + "\n");
}

TofCapture load_tof_capture(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw FileError(dir, "not a folder (or missing)");
  const fs::path capture_path = dir / kCaptureFile;
  const json meta = parse_json_file(capture_path);
  if (!meta.is_object()) throw FileError(capture_path, "expected a JSON object");
  const auto format = meta.find("format");
  if (format == meta.end() || !format->is_string() || *format != kTofCaptureFormat)
    throw FileError(capture_path, std::string("\"format\" must be \"") + kTofCaptureFormat + "\"");
  const int version = int_field(meta, "version", capture_path);
  if (version != kTofCaptureVersion)
    throw FileError(capture_path, "version " + std::to_string(version) +
                                      " is not supported (this program reads version " +
                                      std::to_string(kTofCaptureVersion) + ")");
  const auto views = meta.find("views");
  if (views == meta.end() || !views->is_array())
    throw FileError(capture_path, "missing \"views\" (a list of view folder names)");
  if (views->empty()) throw FileError(capture_path, "the capture has no views");
  std::vector<int> counts;
  if (const auto frames = meta.find("frames"); frames != meta.end()) {
    if (!frames->is_array() || frames->size() != views->size())
      throw FileError(capture_path, "\"frames\" must list one frame count per view");
    for (const json& c : *frames) {
      if (!c.is_number_integer() || c.get<std::int64_t>() < 1 || c.get<std::int64_t>() > kMaxFrames)
        throw FileError(capture_path,
                        "frame counts must be whole numbers in 1.." + std::to_string(kMaxFrames));
      counts.push_back(static_cast<int>(c.get<std::int64_t>()));
    }
  }

  TofCapture capture;
  std::set<std::string> names;
  for (std::size_t v = 0; v < views->size(); ++v) {
    const json& name = (*views)[v];
    if (!name.is_string()) throw FileError(capture_path, "view names must be strings");
    TofView view;
    view.name = name.get<std::string>();
    if (const std::string bad = bad_view_name(view.name); !bad.empty())
      throw FileError(capture_path, bad);
    if (!names.insert(view.name).second)
      throw FileError(capture_path, "view " + quote_token(view.name) + " is listed twice");
    const fs::path view_dir = dir / view.name;
    if (!fs::is_directory(view_dir, ec)) throw FileError(view_dir, "missing view folder");
    view.intrinsics = read_intrinsics(view_dir / kIntrinsicsFile);
    int n = 0;
    if (counts.empty()) {
      n = count_frames(view_dir);
    } else {
      n = counts[v];
      for (int f = 0; f < n; ++f)
        for (const char* kind : {"depth", "amplitude"}) {
          const fs::path p = view_dir / tof_frame_file_name(kind, f);
          if (!fs::is_regular_file(p, ec))
            throw FileError(p, "missing frame " + std::to_string(f) + " of view " + view.name +
                                   " (capture.json lists " + std::to_string(n) + ")");
        }
    }
    view.frames.resize(static_cast<std::size_t>(n));
    for_each_frame(n, [&](int f) {
      view.frames[static_cast<std::size_t>(f)] = read_frame(view_dir, view.intrinsics, f);
    });
    capture.views.push_back(std::move(view));
  }

  const fs::path truth_dir = dir / kTruthDir;
  if (fs::is_directory(truth_dir, ec)) {
    TofTruth truth;
    truth.surface = read_mesh_file(truth_dir / kSurfaceFile);
    const fs::path poses_path = truth_dir / kPosesFile;
    const json doc = parse_json_file(poses_path);
    const auto poses = doc.is_object() ? doc.find("views") : doc.end();
    if (!doc.is_object() || poses == doc.end() || !poses->is_array())
      throw FileError(poses_path, "missing \"views\" (one pose per view)");
    if (poses->size() != capture.views.size())
      throw FileError(poses_path, std::to_string(poses->size()) + " poses for " +
                                      std::to_string(capture.views.size()) + " views");
    for (std::size_t v = 0; v < poses->size(); ++v) {
      const json& entry = (*poses)[v];
      const std::string& expected = capture.views[v].name;
      if (!entry.is_object() || !entry.contains("name") || entry["name"] != expected)
        throw FileError(poses_path, "pose " + std::to_string(v) + " is not named \"" + expected +
                                        "\" (poses follow the views of capture.json)");
      if (!entry.contains("world_to_camera"))
        throw FileError(poses_path, "pose of " + expected + " has no \"world_to_camera\"");
      truth.world_to_camera.push_back(read_pose(entry["world_to_camera"], poses_path, expected));
    }
    capture.truth = std::move(truth);
  }
  return capture;
}

}  // namespace ss::scan
