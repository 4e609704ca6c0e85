#include "core/anim/pose_track_io.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/json_error.hpp"
#include "core/io/text_words.hpp"

#include <tiny_gltf.h>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;
using nlohmann::json;

namespace ss::anim {

namespace {

constexpr double kUnitTolerance = 1e-4;
constexpr std::size_t kMaxFrames = 10'000'000;
// A glTF animation is sampled at the frame rate from its first key to its last, so two keys
// far apart make frames out of nothing: at most about nine hours at 30 fps.
constexpr std::size_t kMaxSampledFrames = 1'000'000;

std::string lower_extension(const fs::path& path) {
  std::string e = path.extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string number_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Collects repairs of one kind and reports them as one line: how many frames, and the first.
class RepairLog {
 public:
  explicit RepairLog(std::string what) : what_(std::move(what)) {}
  void add(const std::string& where, double amount) {
    if (count_++ == 0) {
      first_ = where;
      amount_ = amount;
    }
  }
  void flush(const std::string& source, std::vector<std::string>& out) const {
    if (count_ == 0) return;
    out.push_back(source + ": " + std::to_string(count_) + (count_ == 1 ? " frame " : " frames ") +
                  what_ + " (first: " + first_ + ", " + number_text(amount_) + ")");
  }

 private:
  std::string what_, first_;
  double amount_ = 0;
  std::size_t count_ = 0;
};

// A quaternion from (w, x, y, z) that must be finite and non-zero; normalised, with its norm.
Eigen::Quaternionf unit_quaternion(const double wxyz[4], double* norm) {
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(wxyz[i])) throw std::invalid_argument("rotation is not finite");
  const double n =
      std::sqrt(wxyz[0] * wxyz[0] + wxyz[1] * wxyz[1] + wxyz[2] * wxyz[2] + wxyz[3] * wxyz[3]);
  if (!(n > 1e-9)) throw std::invalid_argument("rotation is a zero quaternion");
  *norm = n;
  return Eigen::Quaternionf(static_cast<float>(wxyz[0] / n), static_cast<float>(wxyz[1] / n),
                            static_cast<float>(wxyz[2] / n), static_cast<float>(wxyz[3] / n));
}

void check_frame_rate(double fps) {
  if (!std::isfinite(fps) || fps <= 0)
    throw std::invalid_argument("frames_per_second must be finite and positive, got " +
                                number_text(fps));
}

// ---- JSON ----

double json_number(const json& v, const std::string& what) {
  if (!v.is_number())
    throw std::invalid_argument(what + " is not a number (" + std::string(v.type_name()) + ")");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw std::invalid_argument(what + " is not finite");
  return d;
}

PoseTrackFile parse_json(const fs::path& path, const std::string& text,
                         const PoseTrackReadOptions& options) {
  const json doc = parse_json_text(path, text);
  PoseTrackFile out;
  RepairLog quats("had non-unit quaternions, normalised");
  RepairLog mats("had non-orthonormal matrices, replaced by the nearest rotation");
  try {
    if (!doc.is_object()) throw std::invalid_argument("the top level is not an object");
    double fps = 30;
    if (doc.contains("frames_per_second")) {
      fps = json_number(doc["frames_per_second"], "frames_per_second");
      check_frame_rate(fps);
    } else if (doc.contains("fps")) {
      fps = json_number(doc["fps"], "fps");
      check_frame_rate(fps);
    } else if (!(options.frames_per_second > 0)) {
      out.warnings.push_back(path.string() + ": no frames_per_second, 30 assumed");
    }
    if (options.frames_per_second > 0) fps = options.frames_per_second;
    check_frame_rate(fps);
    out.track.frames_per_second = fps;
    if (!doc.contains("frames") || !doc["frames"].is_array())
      throw std::invalid_argument("no \"frames\" array");
    const json& frames = doc["frames"];
    if (frames.size() > kMaxFrames)
      throw std::invalid_argument(std::to_string(frames.size()) + " frames, more than " +
                                  std::to_string(kMaxFrames));
    out.track.rotations.reserve(frames.size());
    out.track.translations.reserve(frames.size());
    for (std::size_t f = 0; f < frames.size(); ++f) {
      const std::string at = "frame " + std::to_string(f);
      try {
        const json& fr = frames[f];
        if (!fr.is_object()) throw std::invalid_argument("not an object");
        Eigen::Quaternionf q;
        if (fr.contains("rotation")) {
          const json& r = fr["rotation"];
          if (!r.is_array() || r.size() != 4)
            throw std::invalid_argument("rotation is not an array of 4 numbers (w, x, y, z)");
          double v[4];
          for (int i = 0; i < 4; ++i)
            v[i] =
                json_number(r[static_cast<std::size_t>(i)], "rotation[" + std::to_string(i) + "]");
          double n = 1;
          q = unit_quaternion(v, &n);
          if (std::abs(n - 1.0) > kUnitTolerance) quats.add(at, n);
        } else if (fr.contains("matrix")) {
          const json& m = fr["matrix"];
          Eigen::Matrix3d M;
          if (m.is_array() && m.size() == 3) {
            for (int i = 0; i < 3; ++i) {
              const json& row = m[static_cast<std::size_t>(i)];
              if (!row.is_array() || row.size() != 3)
                throw std::invalid_argument("matrix row " + std::to_string(i) +
                                            " is not an array of 3 numbers");
              for (int j = 0; j < 3; ++j)
                M(i, j) =
                    json_number(row[static_cast<std::size_t>(j)],
                                "matrix[" + std::to_string(i) + "][" + std::to_string(j) + "]");
            }
          } else if (m.is_array() && m.size() == 9) {
            for (int k = 0; k < 9; ++k)
              M(k / 3, k % 3) =
                  json_number(m[static_cast<std::size_t>(k)], "matrix[" + std::to_string(k) + "]");
          } else {
            throw std::invalid_argument("matrix is not 3 rows of 3 numbers (or 9 numbers)");
          }
          double dev = 0;
          q = nearest_rotation(M, &dev);
          if (dev > kUnitTolerance) mats.add(at, dev);
        } else {
          throw std::invalid_argument("no \"rotation\" (w, x, y, z) or \"matrix\"");
        }
        Eigen::Vector3f t = Eigen::Vector3f::Zero();
        if (fr.contains("translation")) {
          const json& tr = fr["translation"];
          if (!tr.is_array() || tr.size() != 3)
            throw std::invalid_argument("translation is not an array of 3 numbers");
          for (int i = 0; i < 3; ++i)
            t[i] = static_cast<float>(json_number(tr[static_cast<std::size_t>(i)],
                                                  "translation[" + std::to_string(i) + "]"));
        }
        out.track.rotations.push_back(q);
        out.track.translations.push_back(t);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(at + ": " + e.what());
      }
    }
  } catch (const std::invalid_argument& e) {
    throw FileError(path, e.what());
  } catch (const json::exception& e) {
    throw FileError(path, json_use_problem(e));
  }
  if (out.track.frame_count() == 0) throw FileError(path, "the track has no frames");
  quats.flush(path.string(), out.warnings);
  mats.flush(path.string(), out.warnings);
  return out;
}

// ---- CSV ----

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string cur;
  for (char c : line) {
    if (c == ',' || c == ';' || c == '\t') {
      fields.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  fields.push_back(trim(cur));
  return fields;
}

std::optional<double> parse_double(const std::string& s, std::errc* error = nullptr) {
  double v = 0;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (b != e && *b == '+') ++b;
  const auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e || b == e) {
    if (error) *error = r.ptr == e && b != e ? r.ec : std::errc::invalid_argument;
    return std::nullopt;
  }
  return v;
}

const char* const kQuatColumns[4] = {"qw", "qx", "qy", "qz"};
const char* const kMatColumns[9] = {"r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"};
const char* const kTransColumns[3] = {"tx", "ty", "tz"};

// parse_csv's state between lines: the header's columns, the frame rate given in a comment,
// the time column's values and what was repaired.
struct CsvTrack {
  explicit CsvTrack(const fs::path& file) : path(file) {}
  const fs::path& path;
  PoseTrackFile out;
  RepairLog quats{"had non-unit quaternions, normalised"};
  RepairLog mats{"had non-orthonormal matrices, replaced by the nearest rotation"};
  double fps = 0;
  std::map<std::string, int> col;
  int columns = 0;
  bool have_header = false;
  bool use_quat = false, use_trans = false;
  std::vector<double> times;
  std::vector<std::size_t> time_lines;
};

// A comment line: "# frames_per_second: 30" (or fps, '=' instead of ':') sets the frame rate;
// anything else is ignored.
void read_csv_comment(const std::string& t, std::size_t line_no, CsvTrack* csv) {
  std::string body = trim(t.substr(1));
  const std::size_t sep = body.find_first_of(":=");
  if (sep == std::string::npos) return;
  const std::string key = lower(trim(body.substr(0, sep)));
  if (key != "frames_per_second" && key != "fps") return;
  const auto v = parse_double(trim(body.substr(sep + 1)));
  if (!v || !std::isfinite(*v) || *v <= 0)
    throw FileError::at_line(
        csv->path, line_no,
        "frames_per_second is not a positive number: " + quote_token(trim(body.substr(sep + 1))));
  csv->fps = *v;
}

// The header line: the column of each name, a rotation as a quaternion or as a matrix (one of
// the two, complete), the translation complete or absent; unknown columns are warned about.
void read_csv_header(const std::string& t, const std::vector<std::string>& fields,
                     std::size_t line_no, CsvTrack* csv) {
  const fs::path& path = csv->path;
  auto& col = csv->col;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string name = lower(fields[i]);
    if (name.empty()) throw FileError::at_line(path, line_no, "empty column name");
    if (col.count(name) && parse_double(name))
      // Frame values in the header: the line ends became separators (tabs, say).
      throw FileError::at_line(path, line_no,
                               "one line, " + std::to_string(fields.size()) +
                                   " columns: the header holds numbers (column " +
                                   std::to_string(i + 1) + " is " + quote_token(name) +
                                   "), as if the line ends had become separators");
    if (col.count(name))
      throw FileError::at_line(path, line_no, "column " + quote_token(name) + " appears twice");
    col[name] = static_cast<int>(i);
  }
  csv->columns = static_cast<int>(fields.size());
  const auto has_all = [&](const char* const* names, int n) {
    int found = 0;
    for (int i = 0; i < n; ++i) found += col.count(names[i]) ? 1 : 0;
    return found;
  };
  const int q = has_all(kQuatColumns, 4), m = has_all(kMatColumns, 9),
            tr = has_all(kTransColumns, 3);
  if (q == 4 && m == 0) {
    csv->use_quat = true;
  } else if (m == 9 && q == 0) {
    csv->use_quat = false;
  } else {
    throw FileError::at_line(path, line_no,
                             "the header needs the columns qw,qx,qy,qz or r00..r22 (one of "
                             "the two), found: " +
                                 quote_token(t));
  }
  if (tr != 0 && tr != 3)
    throw FileError::at_line(path, line_no, "the header has some of tx,ty,tz but not all");
  csv->use_trans = tr == 3;
  std::vector<std::string> unknown;
  for (const auto& [name, index] : col) {
    bool known = name == "frame" || name == "time";
    for (const char* n : kQuatColumns) known |= name == n;
    for (const char* n : kMatColumns) known |= name == n;
    for (const char* n : kTransColumns) known |= name == n;
    if (!known) unknown.push_back(name);
  }
  if (!unknown.empty()) {
    std::string list;  // the first few, quoted, so that the warning stays one short line
    for (std::size_t i = 0; i < std::min<std::size_t>(unknown.size(), 4); ++i)
      list += (list.empty() ? "" : ", ") + quote_token(unknown[i], 24);
    if (unknown.size() > 4) list += " and " + std::to_string(unknown.size() - 4) + " more";
    csv->out.warnings.push_back(path.string() + ":" + std::to_string(line_no) +
                                ": unknown columns ignored: " + list);
  }
  csv->have_header = true;
}

// A frame line: its frame number (consecutive from 0) and time when those columns exist, the
// rotation made a unit quaternion (repairs logged) and the translation.
void read_csv_frame(const std::vector<std::string>& fields, std::size_t line_no, CsvTrack* csv) {
  const fs::path& path = csv->path;
  PoseTrackData& track = csv->out.track;
  if (static_cast<int>(fields.size()) != csv->columns)
    throw FileError::at_line(
        path, line_no,
        std::to_string(fields.size()) + " fields, the header has " + std::to_string(csv->columns));
  if (track.frame_count() >= kMaxFrames)
    throw FileError::at_line(path, line_no, "more than " + std::to_string(kMaxFrames) + " frames");
  const std::size_t frame = track.frame_count();
  const auto value = [&](const std::string& name) {
    const std::string& s = fields[static_cast<std::size_t>(csv->col.at(name))];
    std::errc error{};
    const auto v = parse_double(s, &error);
    if (!v)
      throw FileError::at_line(path, line_no, "column " + name + ": " + number_problem(s, error));
    if (std::isnan(*v)) throw FileError::at_line(path, line_no, "column " + name + " is NaN");
    if (!std::isfinite(*v))
      throw FileError::at_line(path, line_no, "column " + name + " is not finite");
    return *v;
  };
  if (csv->col.count("frame")) {
    const double f = value("frame");
    if (f != static_cast<double>(frame))
      throw FileError::at_line(path, line_no,
                               "frame " + number_text(f) + " where frame " + std::to_string(frame) +
                                   " was expected (frames must be "
                                   "consecutive from 0)");
  }
  if (csv->col.count("time")) {
    csv->times.push_back(value("time"));
    csv->time_lines.push_back(line_no);
  }
  Eigen::Quaternionf q;
  const std::string at = "line " + std::to_string(line_no);
  try {
    if (csv->use_quat) {
      double v[4];
      for (int i = 0; i < 4; ++i) v[i] = value(kQuatColumns[i]);
      double n = 1;
      q = unit_quaternion(v, &n);
      if (std::abs(n - 1.0) > kUnitTolerance) csv->quats.add(at, n);
    } else {
      Eigen::Matrix3d M;
      for (int k = 0; k < 9; ++k) M(k / 3, k % 3) = value(kMatColumns[k]);
      double dev = 0;
      q = nearest_rotation(M, &dev);
      if (dev > kUnitTolerance) csv->mats.add(at, dev);
    }
  } catch (const std::invalid_argument& e) {
    throw FileError::at_line(path, line_no, e.what());
  }
  Eigen::Vector3f tr = Eigen::Vector3f::Zero();
  if (csv->use_trans)
    for (int i = 0; i < 3; ++i) tr[i] = static_cast<float>(value(kTransColumns[i]));
  track.rotations.push_back(q);
  track.translations.push_back(tr);
}

// The frame rate: the options', else the comment's, else from the time column, else 30 (with a
// warning); a time column must agree with it, since frames are uniform samples.
void settle_frame_rate(const PoseTrackReadOptions& options, CsvTrack* csv) {
  const fs::path& path = csv->path;
  const std::vector<double>& times = csv->times;
  double fps = csv->fps;
  if (options.frames_per_second > 0) fps = options.frames_per_second;
  if (fps == 0 && times.size() >= 2) {
    const double span = times.back() - times.front();
    if (!(span > 0))
      throw FileError::at_line(path, csv->time_lines.back(), "times do not increase");
    fps = static_cast<double>(times.size() - 1) / span;
  }
  if (fps == 0) {
    fps = 30;
    csv->out.warnings.push_back(path.string() +
                                ": no '# frames_per_second:' line or time column, 30 assumed");
  }
  try {
    check_frame_rate(fps);
  } catch (const std::invalid_argument& e) {
    throw FileError(path, e.what());
  }
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double expected = times.front() + static_cast<double>(i) / fps;
    if (std::abs(times[i] - expected) > 0.01 / fps)
      throw FileError::at_line(path, csv->time_lines[i],
                               "time " + number_text(times[i]) + " s is off the uniform " +
                                   number_text(fps) + " fps sampling (expected " +
                                   number_text(expected) + " s)");
  }
  csv->out.track.frames_per_second = fps;
}

// One trimmed line by its kind: blank (skipped), a comment, the header, or a frame.
void read_csv_line(const std::string& t, std::size_t line_no, CsvTrack* csv) {
  if (t.empty()) return;
  if (t[0] == '#')
    read_csv_comment(t, line_no, csv);
  else if (!csv->have_header)
    read_csv_header(t, split_fields(t), line_no, csv);
  else
    read_csv_frame(split_fields(t), line_no, csv);
}

PoseTrackFile parse_csv(const fs::path& path, const std::string& text,
                        const PoseTrackReadOptions& options) {
  CsvTrack csv(path);
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const TextLine l = text_line(text, pos);
    const std::string line = text.substr(pos, l.end - pos);
    pos = l.next;
    ++line_no;
    read_csv_line(trim(line), line_no, &csv);
    if (l.end == text.size()) break;
  }
  if (!csv.have_header) throw FileError(path, "no header line (frame,qw,qx,qy,qz,tx,ty,tz)");
  if (csv.out.track.frame_count() == 0) throw FileError(path, "the track has no frames");
  settle_frame_rate(options, &csv);
  csv.quats.flush(path.string(), csv.out.warnings);
  csv.mats.flush(path.string(), csv.out.warnings);
  return std::move(csv.out);
}

// ---- glTF ----

// Reads `count` elements of `components` floats from an accessor (float, or normalised integer
// types as glTF allows for rotations), with bounds checks.
std::vector<float> accessor_floats(const tinygltf::Model& model, int index, int components,
                                   const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    throw std::invalid_argument(what + ": accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = model.accessors[static_cast<std::size_t>(index)];
  const int want_type = components == 1   ? TINYGLTF_TYPE_SCALAR
                        : components == 3 ? TINYGLTF_TYPE_VEC3
                                          : TINYGLTF_TYPE_VEC4;
  if (a.type != want_type)
    throw std::invalid_argument(what + ": accessor " + std::to_string(index) + " has " +
                                std::to_string(tinygltf::GetNumComponentsInType(a.type)) +
                                " components, " + std::to_string(components) + " expected");
  if (a.sparse.isSparse) throw std::invalid_argument(what + ": sparse accessors are not supported");
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(model.bufferViews.size()))
    throw std::invalid_argument(what + ": accessor " + std::to_string(index) +
                                " has no buffer view");
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(a.bufferView)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()))
    throw std::invalid_argument(what + ": buffer view " + std::to_string(a.bufferView) +
                                " has no buffer");
  const std::vector<unsigned char>& data =
      model.buffers[static_cast<std::size_t>(view.buffer)].data;
  int csize = 0;
  switch (a.componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      csize = 4;
      break;
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      csize = 1;
      break;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      csize = 2;
      break;
    default:
      throw std::invalid_argument(what + ": unsupported component type " +
                                  std::to_string(a.componentType));
  }
  if (csize != 4 && !(a.normalized && components == 4))
    throw std::invalid_argument(what +
                                ": integer components are only allowed for normalised "
                                "rotations");
  const std::size_t elem = static_cast<std::size_t>(csize) * static_cast<std::size_t>(components);
  const std::size_t stride = view.byteStride ? view.byteStride : elem;
  if (stride < elem) throw std::invalid_argument(what + ": byte stride smaller than an element");
  const std::size_t count = a.count;
  if (count > kMaxFrames) throw std::invalid_argument(what + ": too many keys");
  const std::size_t start = view.byteOffset + a.byteOffset;
  const std::size_t need = count == 0 ? 0 : start + stride * (count - 1) + elem;
  if (count > 0 &&
      (need > data.size() || a.byteOffset + stride * (count - 1) + elem > view.byteLength))
    throw std::invalid_argument(what + ": accessor " + std::to_string(index) +
                                " reaches beyond its buffer");
  std::vector<float> out(count * static_cast<std::size_t>(components));
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned char* p = data.data() + start + i * stride;
    for (int c = 0; c < components; ++c) {
      float v = 0;
      const unsigned char* q = p + static_cast<std::size_t>(c * csize);
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE:
          v = std::max(static_cast<float>(static_cast<std::int8_t>(*q)) / 127.0f, -1.0f);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = static_cast<float>(*q) / 255.0f;
          break;
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          std::int16_t s;
          std::memcpy(&s, q, 2);
          v = std::max(static_cast<float>(s) / 32767.0f, -1.0f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t s;
          std::memcpy(&s, q, 2);
          v = static_cast<float>(s) / 65535.0f;
          break;
        }
      }
      out[i * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] = v;
    }
  }
  return out;
}

struct Channel {
  std::vector<float> times;
  std::vector<float> values;  // per key: components (x3 for CUBICSPLINE: in, value, out)
  int components = 0;
  std::string interpolation = "LINEAR";
};

Channel load_channel(const tinygltf::Model& model, const tinygltf::Animation& anim,
                     const tinygltf::AnimationChannel& ch, int components,
                     const std::string& what) {
  if (ch.sampler < 0 || ch.sampler >= static_cast<int>(anim.samplers.size()))
    throw std::invalid_argument(what + ": sampler " + std::to_string(ch.sampler) +
                                " does not exist");
  const tinygltf::AnimationSampler& s = anim.samplers[static_cast<std::size_t>(ch.sampler)];
  Channel c;
  c.components = components;
  c.interpolation = s.interpolation.empty() ? "LINEAR" : s.interpolation;
  if (c.interpolation != "LINEAR" && c.interpolation != "STEP" && c.interpolation != "CUBICSPLINE")
    throw std::invalid_argument(what + ": unknown interpolation " + quote_token(c.interpolation));
  c.times = accessor_floats(model, s.input, 1, what + " input");
  c.values = accessor_floats(model, s.output, components, what + " output");
  const std::size_t per_key = c.interpolation == "CUBICSPLINE" ? 3 : 1;
  if (c.times.empty()) throw std::invalid_argument(what + ": no keys");
  if (c.values.size() != c.times.size() * per_key * static_cast<std::size_t>(components))
    throw std::invalid_argument(
        what + ": " + std::to_string(c.times.size()) + " keys but " +
        std::to_string(c.values.size() / static_cast<std::size_t>(components)) + " output values");
  for (std::size_t k = 0; k < c.times.size(); ++k) {
    if (!std::isfinite(c.times[k]))
      throw std::invalid_argument(what + ": key " + std::to_string(k) + " has a non-finite time");
    if (k > 0 && !(c.times[k] > c.times[k - 1]))
      throw std::invalid_argument(
          what + ": key " + std::to_string(k) +
          " does not come after the previous one (t = " + number_text(c.times[k]) + " s)");
    for (std::size_t j = 0; j < per_key * static_cast<std::size_t>(components); ++j)
      if (!std::isfinite(c.values[k * per_key * static_cast<std::size_t>(components) + j]))
        throw std::invalid_argument(what + ": key " + std::to_string(k) +
                                    " (t = " + number_text(c.times[k]) + " s) is not finite");
  }
  return c;
}

// The channel's value at time t (clamped to its key range), `components` floats into out.
void sample_channel(const Channel& c, double t, bool rotation, float* out) {
  const std::size_t n = c.times.size();
  const std::size_t m = static_cast<std::size_t>(c.components);
  const bool cubic = c.interpolation == "CUBICSPLINE";
  const std::size_t per_key = cubic ? 3 * m : m;
  const auto value = [&](std::size_t k) { return c.values.data() + k * per_key + (cubic ? m : 0); };
  if (t <= c.times.front() || n == 1) {
    std::copy(value(0), value(0) + m, out);
    return;
  }
  if (t >= c.times.back()) {
    std::copy(value(n - 1), value(n - 1) + m, out);
    return;
  }
  // t rounded to float may reach the last key while t is below it (the keys are floats): the
  // segment index is clamped to the last segment.
  const std::size_t k = std::min<std::size_t>(
      static_cast<std::size_t>(
          std::upper_bound(c.times.begin(), c.times.end(), static_cast<float>(t)) -
          c.times.begin() - 1),
      n - 2);
  const double t0 = c.times[k], t1 = c.times[k + 1];
  const double u = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  if (c.interpolation == "STEP") {
    std::copy(value(k), value(k) + m, out);
    return;
  }
  if (cubic) {
    const double d = t1 - t0;
    const float* p0 = value(k);
    const float* b0 = c.values.data() + k * per_key + 2 * m;  // out-tangent of key k
    const float* a1 = c.values.data() + (k + 1) * per_key;    // in-tangent of key k + 1
    const float* p1 = value(k + 1);
    const double u2 = u * u, u3 = u2 * u;
    const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2,
                 h11 = u3 - u2;
    for (std::size_t i = 0; i < m; ++i)
      out[i] = static_cast<float>(h00 * p0[i] + h10 * d * b0[i] + h01 * p1[i] + h11 * d * a1[i]);
    if (rotation) {
      Eigen::Map<Eigen::Vector4f> q(out);
      if (q.norm() > 0) q.normalize();
    }
    return;
  }
  if (rotation) {  // glTF stores x, y, z, w; linear rotation keys are slerped
    const float* a = value(k);
    const float* b = value(k + 1);
    const Eigen::Quaternionf qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
    if (qa.norm() == 0 || qb.norm() == 0) {
      std::copy(a, a + m, out);
      return;
    }
    const Eigen::Quaternionf q =
        qa.normalized().slerp(static_cast<float>(u), qb.normalized()).normalized();
    out[0] = q.x();
    out[1] = q.y();
    out[2] = q.z();
    out[3] = q.w();
    return;
  }
  const float* a = value(k);
  const float* b = value(k + 1);
  for (std::size_t i = 0; i < m; ++i) out[i] = static_cast<float>((1 - u) * a[i] + u * b[i]);
}

// Static local transform of a node (matrix or TRS), as a rigid part and its scale.
void node_static(const tinygltf::Node& node, Eigen::Quaterniond* r, Eigen::Vector3d* t,
                 Eigen::Vector3d* s) {
  *r = Eigen::Quaterniond::Identity();
  *t = Eigen::Vector3d::Zero();
  *s = Eigen::Vector3d::Ones();
  if (node.matrix.size() == 16) {
    Eigen::Matrix4d M;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row)
        M(row, c) = node.matrix[static_cast<std::size_t>(4 * c + row)];
    const Eigen::Matrix3d A = M.topLeftCorner<3, 3>();
    for (int c = 0; c < 3; ++c) (*s)[c] = A.col(c).norm();
    *t = M.topRightCorner<3, 1>();
    if (A.allFinite() && std::abs(A.determinant()) > 1e-12 && A.determinant() > 0)
      *r = nearest_rotation(A).cast<double>();
    return;
  }
  if (node.rotation.size() == 4)
    *r = Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
  if (r->norm() > 0) r->normalize();
  if (node.translation.size() == 3)
    *t = Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]);
  if (node.scale.size() == 3) *s = Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]);
}

// The glTF file loaded, without decoding its images (never needed for a pose track).
tinygltf::Model load_gltf_model(const fs::path& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  bool ok = false;
  {
    const std::vector<std::uint8_t> bytes = read_file_bytes(path);
    const std::string base =
        path.has_parent_path() ? path.parent_path().string() : std::string(".");
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(),
                                              static_cast<unsigned int>(bytes.size()), base)
                : loader.LoadASCIIFromString(&model, &err, &warn,
                                             reinterpret_cast<const char*>(bytes.data()),
                                             static_cast<unsigned int>(bytes.size()), base);
  }
  if (!ok) throw FileError(path, "not a loadable glTF file: " + one_line(err.empty() ? warn : err));
  return model;
}

// The node the track follows: the one named in the options, else the first the animation
// rotates or translates.
int tracked_node(const tinygltf::Model& model, const tinygltf::Animation& anim,
                 const std::string& anim_name, const PoseTrackReadOptions& options) {
  int node = -1;
  if (!options.gltf_node.empty()) {
    for (std::size_t n = 0; n < model.nodes.size(); ++n)
      if (model.nodes[n].name == options.gltf_node) {
        node = static_cast<int>(n);
        break;
      }
    if (node < 0) throw std::invalid_argument("no node named " + quote_token(options.gltf_node));
  } else {
    for (const auto& ch : anim.channels)
      if (ch.target_path == "rotation" || ch.target_path == "translation") {
        node = ch.target_node;
        break;
      }
    if (node < 0)
      throw std::invalid_argument(anim_name + " neither rotates nor translates any node");
  }
  if (node < 0 || node >= static_cast<int>(model.nodes.size()))
    throw std::invalid_argument(anim_name + " targets node " + std::to_string(node) +
                                ", which does not exist");
  return node;
}

// Each node's parent (-1 for roots). Throws std::invalid_argument when `node`'s chain of
// parents runs in a cycle, which the glTF specification forbids and which would otherwise be
// followed for ever.
std::vector<int> node_parents(const tinygltf::Model& model, int node) {
  std::vector<int> parent(model.nodes.size(), -1);
  for (std::size_t n = 0; n < model.nodes.size(); ++n)
    for (int c : model.nodes[n].children)
      if (c >= 0 && c < static_cast<int>(model.nodes.size()))
        parent[static_cast<std::size_t>(c)] = static_cast<int>(n);
  std::size_t steps = 0;
  for (int p = parent[static_cast<std::size_t>(node)]; p >= 0;
       p = parent[static_cast<std::size_t>(p)])
    if (++steps > model.nodes.size())
      throw std::invalid_argument("the parents of node " + std::to_string(node) + " form a cycle");
  return parent;
}

// The tracked node's rotation and translation channels, and whether the animation also scales
// it or moves one of its parents (which the track cannot follow, so the caller warns).
struct NodeChannels {
  std::optional<Channel> rot, trans;
  bool parent_animated = false, scale_animated = false;
};
NodeChannels node_channels(const tinygltf::Model& model, const tinygltf::Animation& anim,
                           const std::string& anim_name, int node, const std::vector<int>& parent) {
  NodeChannels out;
  for (std::size_t i = 0; i < anim.channels.size(); ++i) {
    const auto& ch = anim.channels[i];
    const std::string what =
        anim_name + " channel " + std::to_string(i) + " (" + ch.target_path + ")";
    if (ch.target_node == node) {
      if (ch.target_path == "rotation") out.rot = load_channel(model, anim, ch, 4, what);
      if (ch.target_path == "translation") out.trans = load_channel(model, anim, ch, 3, what);
      if (ch.target_path == "scale") out.scale_animated = true;
    } else {
      for (int p = parent[static_cast<std::size_t>(node)]; p >= 0;
           p = parent[static_cast<std::size_t>(p)])
        if (p == ch.target_node) out.parent_animated = true;
    }
  }
  return out;
}

// Static transforms: the node's own (for a path without a channel) and its parents' composed
// (pr, pt); `scaled` when any of them has a scale, which the track ignores.
struct StaticTransforms {
  Eigen::Quaterniond r0, pr = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t0, s0, pt = Eigen::Vector3d::Zero();
  bool scaled = false;
};
StaticTransforms static_transforms(const tinygltf::Model& model, int node,
                                   const std::vector<int>& parent) {
  StaticTransforms st;
  node_static(model.nodes[static_cast<std::size_t>(node)], &st.r0, &st.t0, &st.s0);
  st.scaled = (st.s0 - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() > 1e-6;
  for (int p = parent[static_cast<std::size_t>(node)]; p >= 0;
       p = parent[static_cast<std::size_t>(p)]) {
    Eigen::Quaterniond r;
    Eigen::Vector3d t, s;
    node_static(model.nodes[static_cast<std::size_t>(p)], &r, &t, &s);
    st.scaled |= (s - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff() > 1e-6;
    st.pt = r * st.pt + t;  // parent p applied after the ones below it
    st.pr = r * st.pr;
  }
  return st;
}

// The channels sampled at the track's frame rate from their earliest to their latest key, in
// world coordinates, into track.
void sample_track(const NodeChannels& ch, const StaticTransforms& st, const std::string& anim_name,
                  double fps, PoseTrackData* track) {
  const std::optional<Channel>& rot = ch.rot;
  const std::optional<Channel>& trans = ch.trans;
  double start = std::numeric_limits<double>::infinity(), stop = -start;
  for (const auto* c : {&rot, &trans})
    if (*c) {
      start = std::min(start, static_cast<double>((*c)->times.front()));
      stop = std::max(stop, static_cast<double>((*c)->times.back()));
    }
  const double frames_d = std::floor((stop - start) * fps + 1e-6) + 1;
  if (!(frames_d >= 1) || frames_d > static_cast<double>(kMaxSampledFrames))
    throw std::invalid_argument(anim_name + ": " + number_text(stop - start) + " s at " +
                                number_text(fps) + " fps is too many frames");
  const std::size_t frames = static_cast<std::size_t>(frames_d);
  track->frames_per_second = fps;
  track->rotations.resize(frames);
  track->translations.resize(frames);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = start + static_cast<double>(f) / fps;
    Eigen::Quaterniond r = st.r0;
    Eigen::Vector3d tr = st.t0;
    if (rot) {
      float q[4];
      sample_channel(*rot, t, true, q);
      r = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);
      if (!(r.norm() > 1e-9))
        throw std::invalid_argument(anim_name + ": frame " + std::to_string(f) +
                                    " samples a zero rotation");
      r.normalize();
    }
    if (trans) {
      float v[3];
      sample_channel(*trans, t, false, v);
      tr = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    const Eigen::Quaterniond wr = (st.pr * r).normalized();
    const Eigen::Vector3d wt = st.pr * tr + st.pt;
    track->rotations[f] = wr.cast<float>();
    track->translations[f] = wt.cast<float>();
  }
}

PoseTrackFile parse_gltf(const fs::path& path, const PoseTrackReadOptions& options) {
  const tinygltf::Model model = load_gltf_model(path);
  PoseTrackFile out;
  try {
    if (model.animations.empty()) throw std::invalid_argument("the file has no animations");
    if (options.gltf_animation < 0 ||
        options.gltf_animation >= static_cast<int>(model.animations.size()))
      throw std::invalid_argument("animation " + std::to_string(options.gltf_animation) +
                                  " does not exist (the file has " +
                                  std::to_string(model.animations.size()) + ")");
    const tinygltf::Animation& anim =
        model.animations[static_cast<std::size_t>(options.gltf_animation)];
    const std::string anim_name =
        "animation " + std::to_string(options.gltf_animation) +
        (anim.name.empty() ? std::string() : " " + quote_token(anim.name));
    const int node = tracked_node(model, anim, anim_name, options);
    const std::string node_name =
        "node " + std::to_string(node) +
        (model.nodes[static_cast<std::size_t>(node)].name.empty()
             ? std::string()
             : " " + quote_token(model.nodes[static_cast<std::size_t>(node)].name));

    const std::vector<int> parent = node_parents(model, node);
    const NodeChannels channels = node_channels(model, anim, anim_name, node, parent);
    if (!channels.rot && !channels.trans)
      throw std::invalid_argument(anim_name + " neither rotates nor translates " + node_name);

    const StaticTransforms st = static_transforms(model, node, parent);
    if (channels.scale_animated || st.scaled)
      out.warnings.push_back(path.string() + ": " + node_name +
                             " or its parents are scaled; the scale is ignored");
    if (channels.parent_animated)
      out.warnings.push_back(path.string() + ": " + anim_name + " also animates parents of " +
                             node_name + "; only their static transforms are used");

    const double fps = options.frames_per_second > 0 ? options.frames_per_second : 30.0;
    check_frame_rate(fps);
    sample_track(channels, st, anim_name, fps, &out.track);
    std::vector<std::string> repaired = repair_pose_track(out.track, path.string());
    out.warnings.insert(out.warnings.end(), repaired.begin(), repaired.end());
  } catch (const std::invalid_argument& e) {
    throw FileError(path, e.what());
  }
  return out;
}

std::string json_text(const PoseTrackData& track) {
  json frames = json::array();
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    const auto& q = track.rotations[f];
    const auto& t = track.translations[f];
    frames.push_back(
        {{"rotation", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}});
  }
  json doc = {{"format", "strand-studio pose track"},
              {"frames_per_second", track.frames_per_second},
              {"frames", std::move(frames)}};
  return doc.dump(1) + "\n";
}

std::string csv_text(const PoseTrackData& track) {
  std::string out = "# strand-studio pose track: world from head, metres, quaternions w x y z\n";
  char buf[320];
  std::snprintf(buf, sizeof(buf), "# frames_per_second: %.17g\n", track.frames_per_second);
  out += buf;
  out += "frame,qw,qx,qy,qz,tx,ty,tz\n";
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    const auto& q = track.rotations[f];
    const auto& t = track.translations[f];
    std::snprintf(buf, sizeof(buf), "%zu,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", f, q.w(), q.x(),
                  q.y(), q.z(), t.x(), t.y(), t.z());
    out += buf;
  }
  return out;
}

}  // namespace

Eigen::Quaternionf nearest_rotation(const Eigen::Matrix3d& m, double* deviation) {
  if (!m.allFinite()) throw std::invalid_argument("rotation matrix is not finite");
  const double det = m.determinant();
  if (std::abs(det) < 1e-6) throw std::invalid_argument("rotation matrix is singular");
  if (det < 0)
    throw std::invalid_argument("rotation matrix is a reflection (determinant " + number_text(det) +
                                ")");
  if (deviation)
    *deviation = (m.transpose() * m - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {  // cannot happen for det(m) > 0, kept for rounding at the edge
    Eigen::Matrix3d u = svd.matrixU();
    u.col(2) = -u.col(2);
    r = u * svd.matrixV().transpose();
  }
  return Eigen::Quaterniond(r).normalized().cast<float>();
}

std::vector<std::string> repair_pose_track(PoseTrackData& track, const std::string& source) {
  check_frame_rate(track.frames_per_second);
  if (track.rotations.size() != track.translations.size())
    throw std::invalid_argument(std::to_string(track.rotations.size()) + " rotations for " +
                                std::to_string(track.translations.size()) + " translations");
  RepairLog quats("had non-unit quaternions, normalised");
  for (std::size_t f = 0; f < track.frame_count(); ++f) {
    const std::string at = "frame " + std::to_string(f);
    Eigen::Quaternionf& q = track.rotations[f];
    const double v[4] = {q.w(), q.x(), q.y(), q.z()};
    double n = 1;
    try {
      q = unit_quaternion(v, &n);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(at + ": " + e.what());
    }
    if (std::abs(n - 1.0) > kUnitTolerance) quats.add(at, n);
    if (!track.translations[f].allFinite())
      throw std::invalid_argument(at + ": translation is not finite");
  }
  std::vector<std::string> warnings;
  quats.flush(source, warnings);
  return warnings;
}

PoseTrackFile read_pose_track_json(const fs::path& path, const PoseTrackReadOptions& options) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_json(path, std::string(bytes.begin(), bytes.end()), options);
}

PoseTrackFile read_pose_track_csv(const fs::path& path, const PoseTrackReadOptions& options) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return parse_csv(path, std::string(bytes.begin(), bytes.end()), options);
}

PoseTrackFile read_pose_track_gltf(const fs::path& path, const PoseTrackReadOptions& options) {
  return parse_gltf(path, options);
}

bool is_pose_track_file(const fs::path& path) {
  const std::string e = lower_extension(path);
  return e == ".json" || e == ".csv" || e == ".gltf" || e == ".glb";
}

PoseTrackFile read_pose_track(const fs::path& path, const PoseTrackReadOptions& options) {
  const std::string e = lower_extension(path);
  if (e == ".json") return read_pose_track_json(path, options);
  if (e == ".csv") return read_pose_track_csv(path, options);
  if (e == ".gltf" || e == ".glb") return read_pose_track_gltf(path, options);
  throw FileError(path, "unknown pose track extension " + quote_token(path.extension().string()) +
                            " (.json, .csv, .gltf, .glb)");
}

void write_pose_track(const fs::path& path, const PoseTrackData& track) {
  const std::string e = lower_extension(path);
  if (e != ".json" && e != ".csv")
    throw FileError(path, "pose tracks are written as .json or .csv, not " +
                              quote_token(path.extension().string()));
  PoseTrackData copy = track;
  try {
    repair_pose_track(copy, path.string());
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("cannot write the track: ") + e.what());
  }
  write_file_atomic(path, e == ".json" ? json_text(track) : csv_text(track));
}

}  // namespace ss::anim
