#include "core/io/project_file.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/json_error.hpp"
#include "core/io/text_words.hpp"
#include "core/memory/huge_pages.hpp"
#include "core/scene/mesh.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <numeric>
#include <string>
#include <system_error>
#include <unordered_set>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ss {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// CRC-32, slicing by 8: eight table lookups per 8 input bytes keep saving and loading of large
// strand sets bounded by memory bandwidth rather than by the checksum.

namespace {

using CrcTables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr CrcTables make_crc_tables() {
  CrcTables t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[0][i] = c;
  }
  for (std::uint32_t i = 0; i < 256; ++i)
    for (int s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xFFu];
  return t;
}

constexpr CrcTables kCrc = make_crc_tables();

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc) {
  static_assert(std::endian::native == std::endian::little);
  crc = ~crc;
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  while (n >= 8) {
    std::uint32_t lo, hi;
    std::memcpy(&lo, p, 4);
    std::memcpy(&hi, p + 4, 4);
    lo ^= crc;
    crc = kCrc[7][lo & 0xFF] ^ kCrc[6][(lo >> 8) & 0xFF] ^ kCrc[5][(lo >> 16) & 0xFF] ^
          kCrc[4][lo >> 24] ^ kCrc[3][hi & 0xFF] ^ kCrc[2][(hi >> 8) & 0xFF] ^
          kCrc[1][(hi >> 16) & 0xFF] ^ kCrc[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) crc = kCrc[0][(crc ^ *p++) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

namespace {

static_assert(std::endian::native == std::endian::little,
              "project files are little-endian and written by memcpy");
static_assert(sizeof(OpenMesh::Vec3f) == 3 * sizeof(float));
static_assert(sizeof(Eigen::Quaternionf) == 4 * sizeof(float));
static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float));

constexpr char kMagic[8] = {'\x89', 'S', 'S', 'P', 'R', 'O', 'J', '\n'};
constexpr char kEndMagic[8] = {'S', 'S', 'P', 'R', 'E', 'N', 'D', '\n'};
constexpr std::uint64_t kHeaderSize = 16;  // magic, u32 version, u32 header size
constexpr std::uint64_t kTrailerSize =
    40;  // u64 manifest offset, size, file size, u32 crc, u32 0, magic
constexpr const char* kFormatName = "strand-studio-project";
constexpr std::size_t kChunk = 1 << 20;

// Sanity bounds: far above anything real, low enough that products of them cannot overflow.
constexpr std::int64_t kMaxImageSide = 1 << 16;
constexpr std::int64_t kMaxImageChannels = 64;
constexpr std::int64_t kMaxCameraSide = 1 << 20;
constexpr std::size_t kMaxDistortion = 16;

enum class ElemType { F32, U32, I32, U8 };

const char* type_name(ElemType t) {
  switch (t) {
    case ElemType::F32:
      return "f32";
    case ElemType::U32:
      return "u32";
    case ElemType::I32:
      return "i32";
    case ElemType::U8:
      return "u8";
  }
  return "?";
}

std::size_t type_size(ElemType t) {
  return t == ElemType::U8 ? 1 : 4;
}

bool parse_type(const std::string& name, ElemType* t) {
  for (ElemType c : {ElemType::F32, ElemType::U32, ElemType::I32, ElemType::U8})
    if (name == type_name(c)) {
      *t = c;
      return true;
    }
  return false;
}

constexpr CameraModel kModels[] = {CameraModel::SimplePinhole, CameraModel::Pinhole,
                                   CameraModel::SimpleRadial, CameraModel::Radial,
                                   CameraModel::OpenCV};
constexpr ImageSemantic kSemantics[] = {ImageSemantic::Photo,       ImageSemantic::Mask,
                                        ImageSemantic::Orientation, ImageSemantic::Variance,
                                        ImageSemantic::Confidence,  ImageSemantic::Other,
                                        ImageSemantic::BodyMask};

// ---------------------------------------------------------------------------------------------
// Consistency checks, shared by save (refuse to write what a load would reject) and load.
// Each returns an empty string or a description of the first problem.

std::string first_non_finite(const float* v, std::size_t n, std::size_t per_item,
                             const char* item) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      return std::string("non-finite value at ") + item + " " + std::to_string(i / per_item);
  return "";
}

std::string check_strands(const StrandSetData& d) {
  std::string e = d.validate();
  if (!e.empty()) return e;
  if (!(e = first_non_finite(d.root_normals.data(), d.root_normals.size(), 3, "root normal"))
           .empty())
    return "root_normals: " + e;
  if (!(e = first_non_finite(d.colors.data(), d.colors.size(), 3, "point")).empty())
    return "colors: " + e;
  if (!(e = first_non_finite(d.thickness.data(), d.thickness.size(), 1, "point")).empty())
    return "thickness: " + e;
  return "";
}

std::string check_guides(const GuideSetData& g) {
  std::string e = check_strands(g.curves);
  if (!e.empty()) return "curves: " + e;
  const std::size_t n = g.curves.strand_count();
  if (!g.root_faces.empty() && g.root_faces.size() != n)
    return "root_faces has " + std::to_string(g.root_faces.size()) + " entries for " +
           std::to_string(n) + " guides";
  for (std::size_t i = 0; i < g.root_faces.size(); ++i)
    if (g.root_faces[i] < -1)
      return "root_faces: invalid face " + std::to_string(g.root_faces[i]) + " at guide " +
             std::to_string(i);
  if (g.root_barycentric.rows() != 0 && static_cast<std::size_t>(g.root_barycentric.rows()) != n)
    return "root_barycentric has " + std::to_string(g.root_barycentric.rows()) + " rows for " +
           std::to_string(n) + " guides";
  if (!(e = first_non_finite(g.root_barycentric.data(), g.root_barycentric.size(), 3, "guide"))
           .empty())
    return "root_barycentric: " + e;
  if (g.guide_colors.rows() != 0 && static_cast<std::size_t>(g.guide_colors.rows()) != n)
    return "guide_colors has " + std::to_string(g.guide_colors.rows()) + " rows for " +
           std::to_string(n) + " guides";
  if (!(e = first_non_finite(g.guide_colors.data(), g.guide_colors.size(), 3, "guide")).empty())
    return "guide_colors: " + e;
  return "";
}

std::string check_mesh_arrays(std::span<const float> vertices, std::span<const float> normals,
                              std::span<const std::uint32_t> faces,
                              std::span<const std::uint8_t> labels) {
  if (vertices.size() % 3) return "vertex array length is not a multiple of 3";
  const std::size_t nv = vertices.size() / 3;
  std::string e = first_non_finite(vertices.data(), vertices.size(), 3, "vertex");
  if (!e.empty()) return "vertices: " + e;
  if (!normals.empty() && normals.size() != vertices.size())
    return "normals has " + std::to_string(normals.size() / 3) + " entries for " +
           std::to_string(nv) + " vertices";
  if (!(e = first_non_finite(normals.data(), normals.size(), 3, "vertex")).empty())
    return "normals: " + e;
  if (faces.size() % 3) return "face index array length is not a multiple of 3";
  for (std::size_t f = 0; f < faces.size(); f += 3) {
    const std::uint32_t a = faces[f], b = faces[f + 1], c = faces[f + 2];
    if (a >= nv || b >= nv || c >= nv)
      return "face " + std::to_string(f / 3) + " refers to vertex " +
             std::to_string(std::max({a, b, c})) + " of " + std::to_string(nv);
    if (a == b || b == c || a == c) return "face " + std::to_string(f / 3) + " repeats a vertex";
  }
  if (!labels.empty() && labels.size() != nv)
    return "labels has " + std::to_string(labels.size()) + " entries for " + std::to_string(nv) +
           " vertices";
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] > static_cast<std::uint8_t>(RegionLabel::Face))
      return "labels: unknown region label " + std::to_string(labels[i]) + " at vertex " +
             std::to_string(i);
  return "";
}

bool quaternion_ok(const Eigen::Vector4d& q) {
  return q.allFinite() && q.squaredNorm() > 0;
}

std::string check_camera(const Camera& c) {
  if (c.width < 0 || c.height < 0 || c.width > kMaxCameraSide || c.height > kMaxCameraSide)
    return "image size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
           " out of range";
  if (!std::isfinite(c.fx) || !std::isfinite(c.fy) || !std::isfinite(c.cx) || !std::isfinite(c.cy))
    return "non-finite intrinsics";
  if (c.distortion.size() > kMaxDistortion) return "too many distortion parameters";
  for (double k : c.distortion)
    if (!std::isfinite(k)) return "non-finite distortion parameter";
  if (!quaternion_ok(c.rotation.coeffs())) return "rotation is not a valid quaternion";
  if (!c.translation.allFinite()) return "non-finite translation";
  return "";
}

std::string check_image(const ImageLayerData& d) {
  if (d.width < 0 || d.height < 0 || d.width > kMaxImageSide || d.height > kMaxImageSide)
    return "image size " + std::to_string(d.width) + "x" + std::to_string(d.height) +
           " out of range";
  if (d.channels < 0 || d.channels > kMaxImageChannels)
    return "channel count " + std::to_string(d.channels) + " out of range";
  if (d.pixels.size() != d.expected_size())
    return "pixels has " + std::to_string(d.pixels.size()) + " values, " + std::to_string(d.width) +
           "x" + std::to_string(d.height) + "x" + std::to_string(d.channels) + " needs " +
           std::to_string(d.expected_size());
  return "";
}

std::string check_pose(const PoseTrackData& d) {
  if (!std::isfinite(d.frames_per_second) || d.frames_per_second <= 0)
    return "frames_per_second must be positive";
  if (d.rotations.size() != d.translations.size())
    return std::to_string(d.rotations.size()) + " rotations for " +
           std::to_string(d.translations.size()) + " translations";
  std::string e = first_non_finite(reinterpret_cast<const float*>(d.rotations.data()),
                                   d.rotations.size() * 4, 4, "frame");
  if (!e.empty()) return "rotations: " + e;
  e = first_non_finite(reinterpret_cast<const float*>(d.translations.data()),
                       d.translations.size() * 3, 3, "frame");
  if (!e.empty()) return "translations: " + e;
  return "";
}

std::string check_transform(const Transform& t) {
  if (!t.translation.allFinite()) return "transform: non-finite translation";
  if (!quaternion_ok(t.rotation.coeffs().cast<double>()))
    return "transform: rotation is not a valid quaternion";
  if (!t.scale.allFinite()) return "transform: non-finite scale";
  return "";
}

std::string describe(NodeId id, const std::string& name, NodeKind kind) {
  return "node " + std::to_string(id) + " " + quote_token(name) + " (" + node_kind_name(kind) + ")";
}

template <class T>
Payload null_payload() {
  return Payload(std::shared_ptr<const T>());
}

Payload empty_payload(NodeKind kind) {
  switch (kind) {
    case NodeKind::Group:
      return Payload();
    case NodeKind::Mesh:
      return null_payload<MeshData>();
    case NodeKind::StrandSet:
      return null_payload<StrandSetData>();
    case NodeKind::GuideSet:
      return null_payload<GuideSetData>();
    case NodeKind::CameraRig:
      return null_payload<CameraRigData>();
    case NodeKind::ImageLayer:
      return null_payload<ImageLayerData>();
    case NodeKind::PoseTrack:
      return null_payload<PoseTrackData>();
  }
  return Payload();
}

// ---------------------------------------------------------------------------------------------
// Writing.

// Why a node cannot be saved; becomes a FileError naming the node.
struct SaveProblem {
  std::string message;
};

class BlobTable {
 public:
  // Registers `bytes` bytes at `data` (which must outlive the save) and returns the blob index.
  std::size_t add(const void* data, std::size_t bytes, ElemType type) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    entries_.push_back({p, bytes, type, offset_, crc32({p, bytes})});
    offset_ += bytes;
    return entries_.size() - 1;
  }
  // As add(), keeping `values` alive for the duration of the save.
  template <class T>
  std::size_t add_owned(std::vector<T> values, ElemType type) {
    auto kept = std::make_shared<std::vector<T>>(std::move(values));
    owned_.push_back(kept);
    return add(kept->data(), kept->size() * sizeof(T), type);
  }

  json table() const {
    json t = json::array();
    for (const Entry& e : entries_)
      t.push_back(
          {{"offset", e.offset}, {"size", e.size}, {"type", type_name(e.type)}, {"crc32", e.crc}});
    return t;
  }

  struct Entry {
    const std::uint8_t* data;
    std::size_t size;
    ElemType type;
    std::uint64_t offset;
    std::uint32_t crc;
  };
  const std::vector<Entry>& entries() const { return entries_; }
  std::uint64_t end() const { return offset_; }

 private:
  std::vector<Entry> entries_;
  std::vector<std::shared_ptr<void>> owned_;
  std::uint64_t offset_ = kHeaderSize;
};

json floats_json(const float* v, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

json transform_json(const Transform& t) {
  return {{"translation", floats_json(t.translation.data(), 3)},
          {"rotation", floats_json(t.rotation.coeffs().data(), 4)},
          {"scale", floats_json(t.scale.data(), 3)}};
}

json strands_json(const StrandSetData& d, BlobTable& blobs) {
  return {
      {"positions", blobs.add(d.positions.data(), d.positions.size() * 4, ElemType::F32)},
      {"offsets", blobs.add(d.offsets.data(), d.offsets.size() * 4, ElemType::U32)},
      {"root_normals", blobs.add(d.root_normals.data(), d.root_normals.size() * 4, ElemType::F32)},
      {"colors", blobs.add(d.colors.data(), d.colors.size() * 4, ElemType::F32)},
      {"thickness", blobs.add(d.thickness.data(), d.thickness.size() * 4, ElemType::F32)}};
}

// Returns the payload object; throws SaveProblem when the mesh cannot be written faithfully.
json mesh_json(const MeshData& d, BlobTable& blobs) {
  const TriMesh& m = d.mesh;
  const std::size_t nv = m.n_vertices();
  std::vector<std::uint32_t> faces;
  faces.reserve(m.n_faces() * 3);
  for (auto f : m.faces()) {
    int k = 0;
    for (auto v : m.fv_range(f)) {
      if (k < 3) faces.push_back(static_cast<std::uint32_t>(v.idx()));
      ++k;
    }
    if (k != 3) throw SaveProblem{"face " + std::to_string(f.idx()) + " is not a triangle"};
  }
  const float* points = nv ? m.points()->data() : nullptr;
  const float* normals = nv && m.has_vertex_normals() ? m.vertex_normals()->data() : nullptr;
  const std::size_t normal_count = normals ? nv * 3 : 0;
  const std::string e =
      check_mesh_arrays({points, nv * 3}, {normals, normal_count}, faces, d.labels);
  if (!e.empty()) throw SaveProblem{e};
  json out = {{"vertices", blobs.add(points, nv * 12, ElemType::F32)},
              {"normals", blobs.add(normals, normal_count * 4, ElemType::F32)},
              {"faces", blobs.add_owned(std::move(faces), ElemType::U32)},
              {"labels", blobs.add(d.labels.data(), d.labels.size(), ElemType::U8)},
              {"source_path", d.source_path}};
  if (d.display_color) {
    const auto& c = *d.display_color;
    if (!std::isfinite(c[0]) || !std::isfinite(c[1]) || !std::isfinite(c[2]))
      throw SaveProblem{"display colour is not finite"};
    out["display_color"] = {c[0], c[1], c[2]};
  }
  return out;
}

json camera_json(const Camera& c) {
  return {{"name", c.name},
          {"model", camera_model_name(c.model)},
          {"width", c.width},
          {"height", c.height},
          {"fx", c.fx},
          {"fy", c.fy},
          {"cx", c.cx},
          {"cy", c.cy},
          {"distortion", c.distortion},
          {"rotation", {c.rotation.x(), c.rotation.y(), c.rotation.z(), c.rotation.w()}},
          {"translation", {c.translation.x(), c.translation.y(), c.translation.z()}},
          {"image_path", c.image_path},
          {"mask_path", c.mask_path}};
}

json payload_json(const Node& node, BlobTable& blobs) {
  std::string e;
  switch (payload_kind(node.payload)) {
    case NodeKind::Group:
      return nullptr;
    case NodeKind::Mesh: {
      auto d = node.as<MeshData>();
      if (!d) return nullptr;
      return mesh_json(*d, blobs);
    }
    case NodeKind::StrandSet: {
      auto d = node.as<StrandSetData>();
      if (!d) return nullptr;
      if (!(e = check_strands(*d)).empty()) throw SaveProblem{e};
      return strands_json(*d, blobs);
    }
    case NodeKind::GuideSet: {
      auto d = node.as<GuideSetData>();
      if (!d) return nullptr;
      if (!(e = check_guides(*d)).empty()) throw SaveProblem{e};
      return {
          {"curves", strands_json(d->curves, blobs)},
          {"mesh", d->mesh},
          {"root_faces", blobs.add(d->root_faces.data(), d->root_faces.size() * 4, ElemType::I32)},
          {"root_barycentric",
           blobs.add(d->root_barycentric.data(), d->root_barycentric.size() * 4, ElemType::F32)},
          {"guide_colors",
           blobs.add(d->guide_colors.data(), d->guide_colors.size() * 4, ElemType::F32)}};
    }
    case NodeKind::CameraRig: {
      auto d = node.as<CameraRigData>();
      if (!d) return nullptr;
      json cameras = json::array();
      for (std::size_t i = 0; i < d->cameras.size(); ++i) {
        if (!(e = check_camera(d->cameras[i])).empty())
          throw SaveProblem{"camera " + std::to_string(i) + ": " + e};
        cameras.push_back(camera_json(d->cameras[i]));
      }
      return {{"cameras", cameras}};
    }
    case NodeKind::ImageLayer: {
      auto d = node.as<ImageLayerData>();
      if (!d) return nullptr;
      if (!(e = check_image(*d)).empty()) throw SaveProblem{e};
      return {{"semantic", image_semantic_name(d->semantic)},
              {"camera_index", d->camera_index},
              {"width", d->width},
              {"height", d->height},
              {"channels", d->channels},
              {"pixels", blobs.add(d->pixels.data(), d->pixels.size() * 4, ElemType::F32)},
              {"source_path", d->source_path}};
    }
    case NodeKind::PoseTrack: {
      auto d = node.as<PoseTrackData>();
      if (!d) return nullptr;
      if (!(e = check_pose(*d)).empty()) throw SaveProblem{e};
      return {
          {"frames_per_second", d->frames_per_second},
          {"rotations", blobs.add(d->rotations.data(), d->rotations.size() * 16, ElemType::F32)},
          {"translations",
           blobs.add(d->translations.data(), d->translations.size() * 12, ElemType::F32)}};
    }
  }
  return nullptr;
}

void put_u32(char* p, std::uint32_t v) {
  std::memcpy(p, &v, 4);
}
void put_u64(char* p, std::uint64_t v) {
  std::memcpy(p, &v, 8);
}
std::uint32_t get_u32(const char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
std::uint64_t get_u64(const char* p) {
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}

// ---------------------------------------------------------------------------------------------
// Reading.

// A heap array that, unlike std::vector, leaves its elements uninitialised.
template <class T>
class Buffer {
 public:
  explicit Buffer(std::size_t n) : data_(new T[n]), size_(n) {}
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  operator std::span<const T>() const { return {data_.get(), size_}; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_;
};

struct Blob {
  std::uint64_t offset = 0, size = 0;
  ElemType type = ElemType::U8;
  std::uint32_t crc = 0;
  bool used = false;
};

class ProjectReader {
 public:
  explicit ProjectReader(const fs::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd_ < 0) throw FileError(path, "cannot open: " + std::generic_category().message(errno));
    struct stat st;
    if (::fstat(fd_, &st) != 0) {
      const int error = errno;
      ::close(fd_);
      throw FileError(path, "cannot stat: " + std::generic_category().message(error));
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw FileError(path, "not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~ProjectReader() { ::close(fd_); }
  ProjectReader(const ProjectReader&) = delete;
  ProjectReader& operator=(const ProjectReader&) = delete;

  json load(std::vector<Node>& nodes, NodeId& next_id);

 private:
  [[noreturn]] void fail(const std::string& msg) const { throw FileError(path_, msg); }
  [[noreturn]] void fail_at(std::uint64_t offset, const std::string& msg) const {
    throw FileError::at_offset(path_, offset, msg);
  }

  void read(std::uint64_t offset, void* dst, std::size_t n) const {
    if (offset > size_ || n > size_ - offset) fail_at(size_, "unexpected end of file");
    auto* out = static_cast<char*>(dst);
    std::size_t done = 0;
    while (done < n) {
      const ssize_t r = ::pread(fd_, out + done, n - done, static_cast<off_t>(offset + done));
      if (r < 0) {
        if (errno == EINTR) continue;
        fail_at(offset + done, "read failed: " + std::generic_category().message(errno));
      }
      if (r == 0) fail_at(offset + done, "file shrank while being read");
      done += static_cast<std::size_t>(r);
    }
  }

  // JSON accessors: each names the manifest location in its error.
  const json& member(const json& object, const char* key, const std::string& where) const {
    if (!object.is_object()) fail("manifest: " + where + " is not an object");
    auto it = object.find(key);
    if (it == object.end()) fail("manifest: " + where + " has no \"" + key + "\"");
    return *it;
  }
  std::uint64_t as_u64(const json& v, const std::string& where) const {
    if (v.is_number_unsigned()) return v.get<std::uint64_t>();
    if (v.is_number_integer() && v.get<std::int64_t>() >= 0)
      return static_cast<std::uint64_t>(v.get<std::int64_t>());
    fail("manifest: " + where + " must be a non-negative integer");
  }
  std::int64_t as_int(const json& v, std::int64_t lo, std::int64_t hi,
                      const std::string& where) const {
    std::int64_t x = 0;
    if (v.is_number_unsigned()) {
      const auto u = v.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
        fail("manifest: " + where + " out of range");
      x = static_cast<std::int64_t>(u);
    } else if (v.is_number_integer()) {
      x = v.get<std::int64_t>();
    } else {
      fail("manifest: " + where + " must be an integer");
    }
    if (x < lo || x > hi)
      fail("manifest: " + where + " = " + std::to_string(x) + " out of range [" +
           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  double as_double(const json& v, const std::string& where) const {
    if (!v.is_number()) fail("manifest: " + where + " must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail("manifest: " + where + " is not finite");
    return d;
  }
  bool as_bool(const json& v, const std::string& where) const {
    if (!v.is_boolean()) fail("manifest: " + where + " must be true or false");
    return v.get<bool>();
  }
  std::string as_string(const json& v, const std::string& where) const {
    if (!v.is_string()) fail("manifest: " + where + " must be a string");
    return v.get<std::string>();
  }
  void as_floats(const json& v, float* out, std::size_t n, const std::string& where) const {
    if (!v.is_array() || v.size() != n)
      fail("manifest: " + where + " must be an array of " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) {
      const double d = as_double(v[i], where);
      out[i] = static_cast<float>(d);
      if (!std::isfinite(out[i])) fail("manifest: " + where + " exceeds the float range");
    }
  }
  void as_doubles(const json& v, double* out, std::size_t n, const std::string& where) const {
    if (!v.is_array() || v.size() != n)
      fail("manifest: " + where + " must be an array of " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) out[i] = as_double(v[i], where);
  }

  // Takes the blob referenced by payload[field]; each blob may back one array only, so the
  // memory a load allocates is bounded by the file length.
  const Blob& take(const json& payload, const char* field, ElemType type,
                   const std::string& where) {
    const std::string at = where + "." + field;
    const std::uint64_t index = as_u64(member(payload, field, where), at);
    if (index >= blobs_.size())
      fail("manifest: " + at + " refers to blob " + std::to_string(index) + " of " +
           std::to_string(blobs_.size()));
    Blob& b = blobs_[index];
    if (b.used) fail("manifest: " + at + " reuses blob " + std::to_string(index));
    if (b.type != type)
      fail_at(b.offset, at + ": blob " + std::to_string(index) + " holds " + type_name(b.type) +
                            ", expected " + type_name(type));
    b.used = true;
    return b;
  }
  // Reads a blob into `dst` (blob.size bytes) and verifies its checksum.
  void fill(const Blob& b, void* dst, const std::string& what) const {
    if (b.size == 0) return;
    advise_huge_pages(dst, b.size);
    read(b.offset, dst, b.size);
    const std::uint32_t crc = crc32({static_cast<const std::uint8_t*>(dst), b.size});
    if (crc != b.crc) {
      char text[96];
      std::snprintf(text, sizeof(text), ": checksum mismatch (stored %08x, computed %08x)", b.crc,
                    crc);
      fail_at(b.offset, what + text);
    }
  }
  template <class T>
  std::vector<T> read_vector(const json& payload, const char* field, ElemType type,
                             const std::string& where) {
    const Blob& b = take(payload, field, type, where);
    std::vector<T> v(b.size / sizeof(T));
    fill(b, v.data(), where + "." + field);
    return v;
  }
  // As read_vector, without zero-filling first: for arrays only needed while building a payload.
  template <class T>
  Buffer<T> read_buffer(const json& payload, const char* field, ElemType type,
                        const std::string& where) {
    const Blob& b = take(payload, field, type, where);
    Buffer<T> v(b.size / sizeof(T));
    fill(b, v.data(), where + "." + field);
    return v;
  }
  // A row-major N x 3 float matrix.
  PointMatrix read_points(const json& payload, const char* field, const std::string& where) {
    const Blob& b = take(payload, field, ElemType::F32, where);
    const std::uint64_t n = b.size / 4;
    if (n % 3)
      fail_at(b.offset,
              where + "." + field + ": " + std::to_string(n) + " floats is not a multiple of 3");
    PointMatrix m(static_cast<Eigen::Index>(n / 3), 3);
    fill(b, m.data(), where + "." + field);
    return m;
  }

  void read_header();
  json read_manifest();
  void read_blob_table(const json& manifest);
  Transform read_transform(const json& v, const std::string& where) const;
  StrandSetData read_strands(const json& p, const std::string& where);
  Payload read_payload(NodeKind kind, const json& p, const std::string& where);
  // read_payload per node kind: p the payload object, at its manifest path, where the node's.
  Payload read_mesh(const json& p, const std::string& at, const std::string& where);
  Payload read_strand_set(const json& p, const std::string& at, const std::string& where);
  Payload read_guide_set(const json& p, const std::string& at, const std::string& where);
  Payload read_camera_rig(const json& p, const std::string& at, const std::string& where);
  Payload read_image_layer(const json& p, const std::string& at, const std::string& where);
  Payload read_pose_track(const json& p, const std::string& at, const std::string& where);

  fs::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::uint64_t manifest_offset_ = 0, manifest_size_ = 0;
  std::uint32_t manifest_crc_ = 0;
  std::vector<Blob> blobs_;
};

void ProjectReader::read_header() {
  if (size_ < kHeaderSize + kTrailerSize)
    fail("not a Strand Studio project, or truncated: only " + std::to_string(size_) + " bytes");
  char header[kHeaderSize];
  read(0, header, sizeof(header));
  if (std::memcmp(header, kMagic, sizeof(kMagic)) != 0)
    fail_at(0, "not a Strand Studio project (bad magic)");
  const std::uint32_t version = get_u32(header + 8);
  if (version == 0 || version > kProjectFormatVersion)
    fail_at(8, "format version " + std::to_string(version) +
                   " is not supported (this build reads " + "up to " +
                   std::to_string(kProjectFormatVersion) + ")");
  if (get_u32(header + 12) != kHeaderSize)
    fail_at(12, "unexpected header size " + std::to_string(get_u32(header + 12)));

  char trailer[kTrailerSize];
  const std::uint64_t at = size_ - kTrailerSize;
  read(at, trailer, sizeof(trailer));
  if (std::memcmp(trailer + 32, kEndMagic, sizeof(kEndMagic)) != 0)
    fail_at(at + 32, "truncated or damaged: end marker missing");
  const std::uint64_t recorded_size = get_u64(trailer + 16);
  if (recorded_size != size_)
    fail_at(at + 16, "truncated or damaged: the trailer records " + std::to_string(recorded_size) +
                         " bytes, the file has " + std::to_string(size_));
  manifest_offset_ = get_u64(trailer);
  manifest_size_ = get_u64(trailer + 8);
  manifest_crc_ = get_u32(trailer + 24);
  if (get_u32(trailer + 28) != 0) fail_at(at + 28, "damaged trailer (reserved field is not 0)");
  if (manifest_offset_ < kHeaderSize || manifest_offset_ > at ||
      manifest_size_ != at - manifest_offset_)
    fail_at(at, "damaged trailer: manifest range " + std::to_string(manifest_offset_) + "+" +
                    std::to_string(manifest_size_) + " does not fit the file");
}

json ProjectReader::read_manifest() {
  std::string text(manifest_size_, '\0');
  read(manifest_offset_, text.data(), text.size());
  const std::uint32_t crc =
      crc32({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  if (crc != manifest_crc_) fail_at(manifest_offset_, "manifest checksum mismatch (damaged file)");
  json manifest;
  try {
    manifest = json::parse(text);
  } catch (const json::exception& e) {
    const auto at = json_parse_offset(e, text.size());
    fail_at(manifest_offset_ + at.value_or(0), "manifest: " + json_parse_problem(e, text.size()));
  }
  if (!manifest.is_object()) fail_at(manifest_offset_, "manifest is not a JSON object");
  const json& format = member(manifest, "format", "manifest");
  if (!format.is_string() || format.get<std::string>() != kFormatName)
    fail_at(manifest_offset_, "manifest format is not \"" + std::string(kFormatName) + "\"");
  const std::uint64_t version = as_u64(member(manifest, "version", "manifest"), "version");
  if (version == 0 || version > kProjectFormatVersion)
    fail("manifest version " + std::to_string(version) + " is not supported");
  return manifest;
}

void ProjectReader::read_blob_table(const json& manifest) {
  const json& table = member(manifest, "blobs", "manifest");
  if (!table.is_array()) fail("manifest: blobs must be an array");
  blobs_.resize(table.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    const std::string where = "blobs[" + std::to_string(i) + "]";
    const json& e = table[i];
    Blob& b = blobs_[i];
    b.offset = as_u64(member(e, "offset", where), where + ".offset");
    b.size = as_u64(member(e, "size", where), where + ".size");
    b.crc = static_cast<std::uint32_t>(
        as_int(member(e, "crc32", where), 0, 0xFFFFFFFFll, where + ".crc32"));
    if (!parse_type(as_string(member(e, "type", where), where + ".type"), &b.type))
      fail("manifest: " + where + " has an unknown element type");
    if (b.offset < kHeaderSize || b.offset > manifest_offset_ ||
        b.size > manifest_offset_ - b.offset)
      fail_at(b.offset, where + ": range " + std::to_string(b.offset) + "+" +
                            std::to_string(b.size) + " lies outside the data section [" +
                            std::to_string(kHeaderSize) + ", " + std::to_string(manifest_offset_) +
                            ")");
    if (b.size % type_size(b.type))
      fail_at(b.offset, where + ": " + std::to_string(b.size) + " bytes is not a whole number of " +
                            type_name(b.type));
  }
  // The blobs must tile the data section exactly: no overlap (which would let a small file
  // claim large allocations) and no unchecked gap.
  std::vector<std::size_t> order(blobs_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return blobs_[a].offset < blobs_[b].offset;
  });
  std::uint64_t expect = kHeaderSize;
  for (std::size_t i : order) {
    if (blobs_[i].offset != expect)
      fail_at(expect, "blob " + std::to_string(i) + " starts at " +
                          std::to_string(blobs_[i].offset) + ", expected " +
                          std::to_string(expect) + " (overlap or gap)");
    expect += blobs_[i].size;
  }
  if (expect != manifest_offset_)
    fail_at(expect, "data section has " + std::to_string(manifest_offset_ - expect) +
                        " bytes not covered by any blob");
}

Transform ProjectReader::read_transform(const json& v, const std::string& where) const {
  Transform t;
  as_floats(member(v, "translation", where), t.translation.data(), 3, where + ".translation");
  as_floats(member(v, "rotation", where), t.rotation.coeffs().data(), 4, where + ".rotation");
  as_floats(member(v, "scale", where), t.scale.data(), 3, where + ".scale");
  return t;
}

StrandSetData ProjectReader::read_strands(const json& p, const std::string& where) {
  StrandSetData d;
  d.positions = read_points(p, "positions", where);
  d.offsets = read_vector<std::uint32_t>(p, "offsets", ElemType::U32, where);
  d.root_normals = read_points(p, "root_normals", where);
  d.colors = read_points(p, "colors", where);
  const Blob& t = take(p, "thickness", ElemType::F32, where);
  d.thickness.resize(static_cast<Eigen::Index>(t.size / 4));
  fill(t, d.thickness.data(), where + ".thickness");
  return d;
}

// A mesh: vertices, faces (refused where they make it non-manifold), normals as stored or
// computed, labels and display colour.
Payload ProjectReader::read_mesh(const json& p, const std::string& at, const std::string& where) {
  std::string e;
  const auto vertices = read_buffer<float>(p, "vertices", ElemType::F32, at);
  const auto normals = read_buffer<float>(p, "normals", ElemType::F32, at);
  const auto faces = read_buffer<std::uint32_t>(p, "faces", ElemType::U32, at);
  auto labels = read_vector<std::uint8_t>(p, "labels", ElemType::U8, at);
  if (!(e = check_mesh_arrays(vertices, normals, faces, labels)).empty()) fail(where + ": " + e);
  auto d = std::make_shared<MeshData>();
  TriMesh& m = d->mesh;
  const std::size_t nv = vertices.size() / 3, nf = faces.size() / 3;
  m.reserve(nv, nf * 3 / 2 + 3, nf);
  for (std::size_t v = 0; v < nv; ++v)
    m.add_vertex(TriMesh::Point(vertices[3 * v], vertices[3 * v + 1], vertices[3 * v + 2]));
  const QuietOpenMesh quiet;  // a rejected face is reported below
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fh = m.add_face(OpenMesh::VertexHandle(static_cast<int>(faces[3 * f])),
                               OpenMesh::VertexHandle(static_cast<int>(faces[3 * f + 1])),
                               OpenMesh::VertexHandle(static_cast<int>(faces[3 * f + 2])));
    if (!fh.is_valid())
      fail(where + ": face " + std::to_string(f) + " makes the mesh non-manifold");
  }
  if (normals.empty()) {
    d->update_normals();
  } else {
    for (std::size_t v = 0; v < nv; ++v)
      m.set_normal(OpenMesh::VertexHandle(static_cast<int>(v)),
                   TriMesh::Normal(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]));
    m.update_face_normals();
  }
  d->labels = std::move(labels);
  d->source_path = as_string(member(p, "source_path", at), at + ".source_path");
  if (p.contains("display_color")) {
    std::array<float, 3> c{};
    as_floats(p["display_color"], c.data(), 3, at + ".display_color");
    for (float x : c)
      if (!(x >= 0.f && x <= 1.f)) fail("manifest: " + at + ".display_color outside [0, 1]");
    d->display_color = c;
  }
  return std::shared_ptr<const MeshData>(std::move(d));
}

// A strand set, checked as a whole.
Payload ProjectReader::read_strand_set(const json& p, const std::string& at,
                                       const std::string& where) {
  std::string e;
  auto d = std::make_shared<StrandSetData>(read_strands(p, at));
  if (!(e = check_strands(*d)).empty()) fail(where + ": " + e);
  return std::shared_ptr<const StrandSetData>(std::move(d));
}

// A guide set: its curves and their binding to the scalp mesh.
Payload ProjectReader::read_guide_set(const json& p, const std::string& at,
                                      const std::string& where) {
  std::string e;
  auto d = std::make_shared<GuideSetData>();
  d->curves = read_strands(member(p, "curves", at), at + ".curves");
  d->mesh = as_u64(member(p, "mesh", at), at + ".mesh");
  d->root_faces = read_vector<std::int32_t>(p, "root_faces", ElemType::I32, at);
  d->root_barycentric = read_points(p, "root_barycentric", at);
  d->guide_colors = read_points(p, "guide_colors", at);
  if (!(e = check_guides(*d)).empty()) fail(where + ": " + e);
  return std::shared_ptr<const GuideSetData>(std::move(d));
}

// A camera rig: each camera's model, intrinsics, distortion, pose and image paths.
Payload ProjectReader::read_camera_rig(const json& p, const std::string& at,
                                       const std::string& where) {
  std::string e;
  const json& cameras = member(p, "cameras", at);
  if (!cameras.is_array()) fail("manifest: " + at + ".cameras must be an array");
  auto d = std::make_shared<CameraRigData>();
  d->cameras.resize(cameras.size());
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const json& j = cameras[i];
    const std::string w = at + ".cameras[" + std::to_string(i) + "]";
    Camera& c = d->cameras[i];
    c.name = as_string(member(j, "name", w), w + ".name");
    const std::string model = as_string(member(j, "model", w), w + ".model");
    bool known = false;
    for (std::size_t k = 0; k < std::size(kModels); ++k)
      if (model == camera_model_name(kModels[k])) {
        c.model = kModels[k];
        known = true;
      }
    if (!known) fail("manifest: " + w + ": unknown camera model " + quote_token(model));
    c.width = static_cast<int>(as_int(member(j, "width", w), 0, kMaxCameraSide, w + ".width"));
    c.height = static_cast<int>(as_int(member(j, "height", w), 0, kMaxCameraSide, w + ".height"));
    c.fx = as_double(member(j, "fx", w), w + ".fx");
    c.fy = as_double(member(j, "fy", w), w + ".fy");
    c.cx = as_double(member(j, "cx", w), w + ".cx");
    c.cy = as_double(member(j, "cy", w), w + ".cy");
    const json& dist = member(j, "distortion", w);
    if (!dist.is_array() || dist.size() > kMaxDistortion)
      fail("manifest: " + w + ".distortion must be an array of at most " +
           std::to_string(kMaxDistortion) + " numbers");
    c.distortion.resize(dist.size());
    as_doubles(dist, c.distortion.data(), dist.size(), w + ".distortion");
    as_doubles(member(j, "rotation", w), c.rotation.coeffs().data(), 4, w + ".rotation");
    as_doubles(member(j, "translation", w), c.translation.data(), 3, w + ".translation");
    c.image_path = as_string(member(j, "image_path", w), w + ".image_path");
    c.mask_path = as_string(member(j, "mask_path", w), w + ".mask_path");
    if (!(e = check_camera(c)).empty()) fail(where + ": camera " + std::to_string(i) + ": " + e);
  }
  return std::shared_ptr<const CameraRigData>(std::move(d));
}

// An image layer: its semantic, camera and pixels, whose count must match its size.
Payload ProjectReader::read_image_layer(const json& p, const std::string& at,
                                        const std::string& where) {
  auto d = std::make_shared<ImageLayerData>();
  const std::string semantic = as_string(member(p, "semantic", at), at + ".semantic");
  bool known = false;
  for (ImageSemantic s : kSemantics)
    if (semantic == image_semantic_name(s)) {
      d->semantic = s;
      known = true;
    }
  if (!known) fail("manifest: " + at + ": unknown image semantic " + quote_token(semantic));
  d->camera_index = static_cast<int>(as_int(member(p, "camera_index", at), -1,
                                            std::numeric_limits<int>::max(), at + ".camera_index"));
  d->width = static_cast<int>(as_int(member(p, "width", at), 0, kMaxImageSide, at + ".width"));
  d->height = static_cast<int>(as_int(member(p, "height", at), 0, kMaxImageSide, at + ".height"));
  d->channels =
      static_cast<int>(as_int(member(p, "channels", at), 0, kMaxImageChannels, at + ".channels"));
  const Blob& b = take(p, "pixels", ElemType::F32, at);
  if (b.size / 4 != d->expected_size())
    fail_at(b.offset, where + ": pixels has " + std::to_string(b.size / 4) + " values, " +
                          std::to_string(d->width) + "x" + std::to_string(d->height) + "x" +
                          std::to_string(d->channels) + " needs " +
                          std::to_string(d->expected_size()));
  d->pixels.resize(d->expected_size());
  fill(b, d->pixels.data(), at + ".pixels");
  d->source_path = as_string(member(p, "source_path", at), at + ".source_path");
  return std::shared_ptr<const ImageLayerData>(std::move(d));
}

// A pose track: one rotation per translation.
Payload ProjectReader::read_pose_track(const json& p, const std::string& at,
                                       const std::string& where) {
  std::string e;
  auto d = std::make_shared<PoseTrackData>();
  d->frames_per_second = as_double(member(p, "frames_per_second", at), at + ".frames_per_second");
  const Blob& r = take(p, "rotations", ElemType::F32, at);
  const Blob& t = take(p, "translations", ElemType::F32, at);
  if (r.size % 16) fail_at(r.offset, where + ": rotations is not a whole number of quaternions");
  if (t.size % 12) fail_at(t.offset, where + ": translations is not a whole number of vectors");
  if (r.size / 16 != t.size / 12)
    fail(where + ": " + std::to_string(r.size / 16) + " rotations for " +
         std::to_string(t.size / 12) + " translations");
  d->rotations.resize(r.size / 16);
  d->translations.resize(t.size / 12);
  fill(r, d->rotations.data(), at + ".rotations");
  fill(t, d->translations.data(), at + ".translations");
  if (!(e = check_pose(*d)).empty()) fail(where + ": " + e);
  return std::shared_ptr<const PoseTrackData>(std::move(d));
}

Payload ProjectReader::read_payload(NodeKind kind, const json& p, const std::string& where) {
  if (kind == NodeKind::Group) {
    if (!p.is_null()) fail("manifest: " + where + ": a Group has no payload");
    return Payload();
  }
  if (p.is_null()) return empty_payload(kind);
  if (!p.is_object()) fail("manifest: " + where + ".payload must be an object or null");
  const std::string at = where + ".payload";
  switch (kind) {
    case NodeKind::Group:
      break;
    case NodeKind::Mesh:
      return read_mesh(p, at, where);
    case NodeKind::StrandSet:
      return read_strand_set(p, at, where);
    case NodeKind::GuideSet:
      return read_guide_set(p, at, where);
    case NodeKind::CameraRig:
      return read_camera_rig(p, at, where);
    case NodeKind::ImageLayer:
      return read_image_layer(p, at, where);
    case NodeKind::PoseTrack:
      return read_pose_track(p, at, where);
  }
  return Payload();
}

json ProjectReader::load(std::vector<Node>& nodes, NodeId& next_id) {
  read_header();
  const json manifest = read_manifest();
  read_blob_table(manifest);

  const json& list = member(manifest, "nodes", "manifest");
  if (!list.is_array()) fail("manifest: nodes must be an array");
  std::unordered_set<NodeId> seen;
  NodeId max_id = 0;
  nodes.clear();
  nodes.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& j = list[i];
    std::string where = "nodes[" + std::to_string(i) + "]";
    Node n;
    n.id = as_u64(member(j, "id", where), where + ".id");
    if (n.id == 0) fail("manifest: " + where + " has id 0");
    if (!seen.insert(n.id).second)
      fail("manifest: " + where + " repeats node id " + std::to_string(n.id));
    max_id = std::max(max_id, n.id);
    const std::string kind = as_string(member(j, "kind", where), where + ".kind");
    if (!parse_node_kind(kind, &n.kind))
      fail("manifest: " + where + " has unknown kind " + quote_token(kind));
    n.name = as_string(member(j, "name", where), where + ".name");
    const std::string node_where = describe(n.id, n.name, n.kind);
    n.parent = as_u64(member(j, "parent", where), where + ".parent");
    if (n.parent != 0 && (n.parent == n.id || !seen.count(n.parent)))
      fail(node_where + ": parent " + std::to_string(n.parent) + " is not an earlier node");
    n.local = read_transform(member(j, "transform", where), where + ".transform");
    if (const std::string e = check_transform(n.local); !e.empty()) fail(node_where + ": " + e);
    n.visible = as_bool(member(j, "visible", where), where + ".visible");
    n.selected = as_bool(member(j, "selected", where), where + ".selected");
    n.payload = read_payload(n.kind, member(j, "payload", where), node_where);
    nodes.push_back(std::move(n));
  }
  next_id = as_u64(member(manifest, "next_id", "manifest"), "next_id");
  if (next_id <= max_id)
    fail("manifest: next_id " + std::to_string(next_id) + " does not exceed node id " +
         std::to_string(max_id));
  for (std::size_t i = 0; i < blobs_.size(); ++i)
    if (!blobs_[i].used)
      fail_at(blobs_[i].offset, "blob " + std::to_string(i) + " is not referenced by any node");

  auto it = manifest.find("studio");
  if (it == manifest.end() || it->is_null()) return json::object();
  return *it;
}

void write_project(const fs::path& path, const std::string& manifest, const BlobTable& blobs,
                   const ProjectSaveOptions& options) {
  const std::uint64_t data_end = blobs.end();
  const std::uint64_t total = data_end + manifest.size() + kTrailerSize;
  char header[kHeaderSize];
  std::memcpy(header, kMagic, sizeof(kMagic));
  put_u32(header + 8, kProjectFormatVersion);
  put_u32(header + 12, kHeaderSize);
  char trailer[kTrailerSize];
  put_u64(trailer, data_end);
  put_u64(trailer + 8, manifest.size());
  put_u64(trailer + 16, total);
  put_u32(trailer + 24,
          crc32({reinterpret_cast<const std::uint8_t*>(manifest.data()), manifest.size()}));
  put_u32(trailer + 28, 0);
  std::memcpy(trailer + 32, kEndMagic, sizeof(kEndMagic));

  write_file_atomic(path, [&](std::ostream& out) {
    std::size_t written = 0, next_report = kChunk;
    auto put = [&](const void* data, std::size_t size) {
      const char* p = static_cast<const char*>(data);
      while (size > 0 && out) {
        const std::size_t n = std::min(size, kChunk);
        out.write(p, static_cast<std::streamsize>(n));
        p += n;
        size -= n;
        written += n;
        if (written >= next_report && options.on_progress) {
          options.on_progress(written, total);
          next_report = written + kChunk;
        }
      }
    };
    put(header, sizeof(header));
    for (const auto& blob : blobs.entries()) put(blob.data, blob.size);
    put(manifest.data(), manifest.size());
    put(trailer, sizeof(trailer));
    if (out && options.on_progress) options.on_progress(written, total);
  });
}

}  // namespace

void save_project(const Scene& scene, const fs::path& path, const ProjectSaveOptions& options) {
  save_project(scene, path, json::object(), options);
}

void save_project(const Scene& scene, const fs::path& path, const json& studio_state,
                  const ProjectSaveOptions& options) {
  BlobTable blobs;
  json nodes = json::array();
  for (NodeId id : scene.order()) {
    const Node* node = scene.find(id);
    if (!node) continue;
    const NodeKind kind = payload_kind(node->payload);
    const std::string where = describe(node->id, node->name, kind);
    if (const std::string e = check_transform(node->local); !e.empty())
      throw FileError(path, "cannot save " + where + ": " + e);
    json payload;
    try {
      payload = payload_json(*node, blobs);
    } catch (const SaveProblem& e) {
      throw FileError(path, "cannot save " + where + ": " + e.message);
    }
    nodes.push_back({{"id", node->id},
                     {"kind", node_kind_name(kind)},
                     {"name", node->name},
                     {"parent", node->parent},
                     {"transform", transform_json(node->local)},
                     {"visible", node->visible},
                     {"selected", node->selected},
                     {"payload", std::move(payload)}});
  }
  json manifest = {{"format", kFormatName},
                   {"version", kProjectFormatVersion},
                   {"next_id", scene.next_id()},
                   {"nodes", std::move(nodes)},
                   {"blobs", blobs.table()},
                   {"studio", studio_state.is_null() ? json::object() : studio_state}};
  // Names and paths that are not valid UTF-8 get U+FFFD rather than failing the save.
  const std::string text = manifest.dump(1, ' ', false, json::error_handler_t::replace);
  write_project(path, text, blobs, options);
}

json load_project(const fs::path& path, Scene& out) {
  std::vector<Node> nodes;
  NodeId next_id = 1;
  json studio;
  {
    ProjectReader reader(path);
    try {
      studio = reader.load(nodes, next_id);
    } catch (const FileError&) {
      throw;
    } catch (const json::exception& e) {
      throw FileError(path, "manifest: " + json_use_problem(e));
    } catch (const std::bad_alloc&) {
      throw FileError(path, "out of memory while loading");
    }
  }
  out.clear();
  for (const Node& node : nodes) out.restore(node.id, node);
  out.set_next_id(next_id);
  return studio;
}

}  // namespace ss
