#include "core/io/gltf_import.hpp"

#include "core/io/text_words.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace ss {

namespace {

namespace fs = std::filesystem;

// Sizes past which a file is refused rather than allocated for (hostile counts).
constexpr std::uint64_t kMaxElements = 1ull << 28;
constexpr std::uint64_t kMaxViewlessElements = 1ull << 24;  // sparse accessors start from zeros
constexpr std::uint64_t kMaxStride = 252;                   // the specification's maximum
constexpr int kMaxNodeDepth = 256;

std::uint32_t u32_at(const std::vector<std::uint8_t>& b, std::size_t at) {
  std::uint32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

// The GLB container checked before tinygltf sees it, so a bad length is named precisely.
void check_glb_chunks(const std::vector<std::uint8_t>& b, const fs::path& path) {
  if (b.size() < 20) throw FileError::at_offset(path, b.size(), "GLB shorter than its header");
  const std::uint32_t version = u32_at(b, 4), length = u32_at(b, 8);
  if (version != 2)
    throw FileError::at_offset(path, 4, "GLB version " + std::to_string(version) + " (2 expected)");
  if (length != b.size())
    throw FileError::at_offset(path, 8,
                               "GLB header length " + std::to_string(length) +
                                   " differs from the file size " + std::to_string(b.size()));
  std::size_t at = 12;
  for (int chunk = 0; at < b.size(); ++chunk) {
    if (b.size() - at < 8)
      throw FileError::at_offset(
          path, at, "GLB chunk " + std::to_string(chunk) + " header runs past the end of the file");
    const std::uint64_t chunk_length = u32_at(b, at);
    if (chunk_length > b.size() - at - 8)
      throw FileError::at_offset(path, at,
                                 "GLB chunk " + std::to_string(chunk) + " length " +
                                     std::to_string(chunk_length) +
                                     " runs past the end of the file (" +
                                     std::to_string(b.size() - at - 8) + " bytes left)");
    if (chunk == 0 && u32_at(b, at + 4) != 0x4E4F534A)
      throw FileError::at_offset(path, at + 4, "the first GLB chunk is not JSON");
    at += 8 + chunk_length;
  }
}

tinygltf::Model load_model(const fs::path& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  if (bytes.size() > 0xFFFFFFF0u) throw FileError(path, "glTF files of 4 GiB or more");
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) check_glb_chunks(bytes, path);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int,
                           const unsigned char*, int, void*) { return true; },
                        nullptr);
  std::string err, warn;
  const std::string base = path.has_parent_path() ? path.parent_path().string() : ".";
  const auto size = static_cast<unsigned int>(bytes.size());
  const bool ok =
      binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), size, base)
             : loader.LoadASCIIFromString(&model, &err, &warn,
                                          reinterpret_cast<const char*>(bytes.data()), size, base);
  if (!ok) throw FileError(path, "not a readable glTF file: " + one_line(err.empty() ? warn : err));
  return model;
}

// One accessor's elements as floats or integers, bounds-checked against its buffer.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const fs::path& path) : model_(model), path_(path) {}

  // `components` values per element (normalised integers scaled to [0, 1] or [-1, 1]).
  std::vector<float> floats(int index, int components, const std::string& what) const {
    const tinygltf::Accessor& a = accessor(index, what);
    if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)) != components)
      fail(what, "has " + std::to_string(tinygltf::GetNumComponentsInType(a.type)) +
                     " components, " + std::to_string(components) + " expected");
    // Checked before allocating, so a count the file cannot hold is an error, not an allocation.
    if (a.bufferView >= 0)
      elements(a.bufferView, a.byteOffset, a.count, a.componentType, components, what);
    else if (!a.sparse.isSparse)
      fail(what, "accessor without a buffer view");
    else if (a.count > kMaxViewlessElements)
      fail(what, "sparse accessor of " + std::to_string(a.count) + " elements without a view");
    std::vector<float> out(a.count * static_cast<std::size_t>(components));
    if (a.bufferView >= 0)
      for_each(a.bufferView, a.byteOffset, a.count, a.componentType, components, what,
               [&](std::size_t i, const std::uint8_t* p) {
                 for (int c = 0; c < components; ++c)
                   out[i * components + c] = component(p, a.componentType, c, a.normalized);
               });
    apply_sparse(a, components, what, out);
    return out;
  }

  // Unsigned integer scalars (indices), or 0, 1, ... `count` - 1 when `index` is -1.
  std::vector<std::uint32_t> indices(int index, std::size_t count, const std::string& what) const {
    std::vector<std::uint32_t> out;
    if (index < 0) {
      out.resize(count);
      for (std::size_t i = 0; i < count; ++i) out[i] = static_cast<std::uint32_t>(i);
      return out;
    }
    const tinygltf::Accessor& a = accessor(index, what);
    if (a.type != TINYGLTF_TYPE_SCALAR) fail(what, "indices are not scalars");
    if (a.sparse.isSparse) fail(what, "sparse index accessors are not supported");
    if (a.bufferView < 0) fail(what, "indices without a buffer view");
    elements(a.bufferView, a.byteOffset, a.count, a.componentType, 1, what);
    out.resize(a.count);
    for_each(a.bufferView, a.byteOffset, a.count, a.componentType, 1, what,
             [&](std::size_t i, const std::uint8_t* p) { out[i] = integer(p, a.componentType); });
    return out;
  }

  std::size_t count(int index, const std::string& what) const {
    return accessor(index, what).count;
  }

 private:
  [[noreturn]] void fail(const std::string& what, const std::string& problem) const {
    throw FileError(path_, what + ": " + problem);
  }

  const tinygltf::Accessor& accessor(int index, const std::string& what) const {
    if (index < 0 || index >= static_cast<int>(model_.accessors.size()))
      fail(what, "accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model_.accessors[static_cast<std::size_t>(index)];
    if (a.count > kMaxElements) fail(what, "accessor of " + std::to_string(a.count) + " elements");
    return a;
  }

  static int component_size(int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return 1;
      case TINYGLTF_COMPONENT_TYPE_SHORT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
        return 2;
      case TINYGLTF_COMPONENT_TYPE_INT:
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return 4;
      default:
        return 0;
    }
  }

  static std::uint32_t integer(const std::uint8_t* p, int type) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        return *p;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      default: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
    }
  }

  static float component(const std::uint8_t* p, int type, int c, bool normalized) {
    const std::uint8_t* q = p + c * component_size(type);
    float raw = 0, unit = 1, lowest = -1;
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        std::memcpy(&raw, q, 4);
        return raw;
      case TINYGLTF_COMPONENT_TYPE_BYTE:
        raw = static_cast<float>(static_cast<std::int8_t>(*q)), unit = 127.f;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        raw = static_cast<float>(*q), unit = 255.f, lowest = 0;
        break;
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        std::int16_t v;
        std::memcpy(&v, q, 2);
        raw = static_cast<float>(v), unit = 32767.f;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, q, 2);
        raw = static_cast<float>(v), unit = 65535.f, lowest = 0;
        break;
      }
      default: {
        std::uint32_t v;
        std::memcpy(&v, q, 4);
        raw = type == TINYGLTF_COMPONENT_TYPE_INT ? static_cast<float>(static_cast<std::int32_t>(v))
                                                  : static_cast<float>(v);
        unit = 4294967295.f, lowest = type == TINYGLTF_COMPONENT_TYPE_INT ? -1.f : 0.f;
      }
    }
    return normalized ? std::max(raw / unit, lowest) : raw;
  }

  // Where `count` elements of a buffer view start and how far apart they are, after checking
  // that the last one ends inside the view and the view inside its buffer.
  struct Elements {
    const std::uint8_t* base = nullptr;
    std::size_t stride = 0;
  };
  Elements elements(int view_index, std::size_t offset, std::size_t count, int type, int components,
                    const std::string& what) const {
    const int csize = component_size(type);
    if (csize == 0) fail(what, "unknown component type " + std::to_string(type));
    if (view_index < 0 || view_index >= static_cast<int>(model_.bufferViews.size()))
      fail(what, "buffer view " + std::to_string(view_index) + " does not exist");
    const tinygltf::BufferView& view = model_.bufferViews[static_cast<std::size_t>(view_index)];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(model_.buffers.size()))
      fail(what, "buffer view " + std::to_string(view_index) + " has no buffer");
    const auto& data = model_.buffers[static_cast<std::size_t>(view.buffer)].data;
    const std::uint64_t elem = static_cast<std::uint64_t>(csize) * components;
    const std::uint64_t stride = view.byteStride ? view.byteStride : elem;
    if (stride < elem || stride > kMaxStride)
      fail(what, "byte stride " + std::to_string(stride) + " outside [element size, 252]");
    const std::uint64_t end = count == 0 ? offset : offset + stride * (count - 1) + elem;
    if (end > view.byteLength || view.byteOffset > data.size() ||
        view.byteLength > data.size() - view.byteOffset)
      fail(what, "reaches past the end of its buffer view (" + std::to_string(end) + " > " +
                     std::to_string(view.byteLength) + " bytes, or the view past its buffer)");
    return {data.data() + view.byteOffset + offset, static_cast<std::size_t>(stride)};
  }

  // Calls visit(i, bytes of element i) for `count` checked elements of a buffer view.
  template <class Visit>
  void for_each(int view_index, std::size_t offset, std::size_t count, int type, int components,
                const std::string& what, Visit visit) const {
    const Elements e = elements(view_index, offset, count, type, components, what);
    for (std::size_t i = 0; i < count; ++i) visit(i, e.base + i * e.stride);
  }

  void apply_sparse(const tinygltf::Accessor& a, int components, const std::string& what,
                    std::vector<float>& out) const {
    if (!a.sparse.isSparse) return;
    const auto& s = a.sparse;
    if (s.count < 0 || static_cast<std::uint64_t>(s.count) > a.count)
      fail(what, "sparse count " + std::to_string(s.count) + " exceeds the accessor's");
    const auto n = static_cast<std::size_t>(s.count);
    std::vector<std::uint32_t> at(n);
    for_each(s.indices.bufferView, static_cast<std::size_t>(s.indices.byteOffset), n,
             s.indices.componentType, 1, what + " (sparse indices)",
             [&](std::size_t i, const std::uint8_t* p) {
               at[i] = integer(p, s.indices.componentType);
               if (at[i] >= a.count)
                 fail(what, "sparse index " + std::to_string(at[i]) + " out of range");
             });
    for_each(s.values.bufferView, static_cast<std::size_t>(s.values.byteOffset), n, a.componentType,
             components, what + " (sparse values)", [&](std::size_t i, const std::uint8_t* p) {
               for (int c = 0; c < components; ++c)
                 out[at[i] * components + c] = component(p, a.componentType, c, a.normalized);
             });
  }

  const tinygltf::Model& model_;
  const fs::path& path_;
};

Eigen::Matrix4d local_matrix(const tinygltf::Node& n) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) return Eigen::Map<const Eigen::Matrix4d>(n.matrix.data());
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3)
    t.translate(Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2])
                 .normalized());
  if (n.scale.size() == 3) t.scale(Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]));
  m = t.matrix();
  return m;
}

class GeometryCollector {
 public:
  GeometryCollector(const tinygltf::Model& model, const fs::path& path)
      : model_(model), path_(path), reader_(model, path) {}

  void visit(int node, const Eigen::Matrix4d& parent, int depth) {
    if (node < 0 || node >= static_cast<int>(model_.nodes.size()))
      throw FileError(path_, "node " + std::to_string(node) + " does not exist");
    if (depth > kMaxNodeDepth)
      throw FileError(path_,
                      "nodes nested deeper than " + std::to_string(kMaxNodeDepth) + " (a cycle?)");
    const tinygltf::Node& n = model_.nodes[static_cast<std::size_t>(node)];
    const Eigen::Matrix4d world = parent * local_matrix(n);
    if (!world.allFinite())
      throw FileError(path_, "node " + std::to_string(node) + " has a non-finite transform");
    if (n.mesh >= 0) add_mesh(n.mesh, world.cast<float>());
    for (int child : n.children) visit(child, world, depth + 1);
  }

  GltfGeometry take() {
    if (!colors_complete_ || colors_.size() != points_.size()) colors_.clear();
    out_.strands = StrandSetData::from_polylines(polylines_);
    if (!colors_.empty()) {
      out_.strands.colors.resize(static_cast<Eigen::Index>(colors_.size()), 3);
      for (std::size_t i = 0; i < colors_.size(); ++i)
        out_.strands.colors.row(static_cast<Eigen::Index>(i)) = colors_[i].transpose();
    }
    return std::move(out_);
  }

 private:
  void add_mesh(int mesh, const Eigen::Matrix4f& world) {
    if (mesh >= static_cast<int>(model_.meshes.size()))
      throw FileError(path_, "mesh " + std::to_string(mesh) + " does not exist");
    const auto& primitives = model_.meshes[static_cast<std::size_t>(mesh)].primitives;
    first_vertex_.clear();
    for (std::size_t p = 0; p < primitives.size(); ++p) {
      const std::string what = "mesh " + std::to_string(mesh) + " primitive " + std::to_string(p);
      const tinygltf::Primitive& prim = primitives[p];
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode == TINYGLTF_MODE_TRIANGLES)
        add_triangles(prim, world, what);
      else if (mode == TINYGLTF_MODE_LINE || mode == TINYGLTF_MODE_LINE_STRIP)
        add_lines(prim, world, mode == TINYGLTF_MODE_LINE_STRIP, what);
      else
        ++out_.skipped_primitives;
    }
  }

  std::vector<Eigen::Vector3f> positions(const tinygltf::Primitive& prim,
                                         const Eigen::Matrix4f& world, const std::string& what) {
    const auto it = prim.attributes.find("POSITION");
    if (it == prim.attributes.end()) throw FileError(path_, what + ": no POSITION attribute");
    const std::vector<float> xyz = reader_.floats(it->second, 3, what + " POSITION");
    std::vector<Eigen::Vector3f> out(xyz.size() / 3);
    for (std::size_t v = 0; v < out.size(); ++v) {
      const Eigen::Vector3f p(xyz[3 * v], xyz[3 * v + 1], xyz[3 * v + 2]);
      out[v] = (world * p.homogeneous()).hnormalized();
      if (!out[v].allFinite() || out[v].cwiseAbs().maxCoeff() > 3.0e38f)
        throw FileError(path_,
                        what + ": vertex " + std::to_string(v) + " has a non-finite position");
    }
    return out;
  }

  std::vector<std::uint32_t> checked_indices(const tinygltf::Primitive& prim, std::size_t vertices,
                                             const std::string& what) {
    std::vector<std::uint32_t> index = reader_.indices(prim.indices, vertices, what + " indices");
    for (std::uint32_t i : index)
      if (i >= vertices)
        throw FileError(path_, what + ": index " + std::to_string(i) + " out of range (" +
                                   std::to_string(vertices) + " vertices)");
    return index;
  }

  // Primitives of one mesh that share a POSITION accessor (one primitive per material) share
  // their vertices, as they do in the file.
  void add_triangles(const tinygltf::Primitive& prim, const Eigen::Matrix4f& world,
                     const std::string& what) {
    MeshSoup& soup = out_.triangles;
    const int accessor = prim.attributes.count("POSITION") ? prim.attributes.at("POSITION") : -1;
    auto [at, fresh] = first_vertex_.try_emplace(accessor, 0);
    std::size_t vertices = 0;
    if (fresh) {
      const std::vector<Eigen::Vector3f> p = positions(prim, world, what);
      at->second = static_cast<std::uint32_t>(soup.vertex_count());
      for (const Eigen::Vector3f& q : p) soup.xyz.insert(soup.xyz.end(), {q.x(), q.y(), q.z()});
      vertices = p.size();
    } else {
      vertices = reader_.count(accessor, what + " POSITION");
    }
    const std::uint32_t first = at->second;
    const std::vector<std::uint32_t> index = checked_indices(prim, vertices, what);
    label_vertices(prim, first, vertices, index, what);
    std::vector<std::uint32_t> ids(3);
    for (std::size_t t = 0; t + 2 < index.size(); t += 3) {
      for (int c = 0; c < 3; ++c) ids[static_cast<std::size_t>(c)] = first + index[t + c];
      add_polygon(soup, ids, triangle_number_++);
    }
  }

  // Region labels of the vertices a primitive uses: its "_REGION" attribute (per vertex, as
  // write_gltf writes it), else its material's name when that names a region (first primitive
  // wins at shared vertices). The mesh keeps labels only when every vertex got one.
  void label_vertices(const tinygltf::Primitive& prim, std::uint32_t first, std::size_t vertices,
                      const std::vector<std::uint32_t>& index, const std::string& what) {
    MeshSoup& soup = out_.triangles;
    soup.labels.resize(soup.vertex_count(), -1);
    if (const auto it = prim.attributes.find("_REGION"); it != prim.attributes.end()) {
      const std::vector<float> l = reader_.floats(it->second, 1, what + " _REGION");
      if (l.size() != vertices) fail_labels(what, "_REGION has a value per vertex missing");
      for (std::size_t v = 0; v < vertices; ++v) {
        if (!(l[v] >= 0.f && l[v] <= 255.f)) fail_labels(what, "_REGION value outside 0..255");
        soup.labels[first + v] = std::lround(l[v]);
      }
      return;
    }
    if (prim.material < 0 || prim.material >= static_cast<int>(model_.materials.size())) return;
    const std::string& name = model_.materials[static_cast<std::size_t>(prim.material)].name;
    for (int l = 0; l <= static_cast<int>(RegionLabel::Face); ++l) {
      if (name != region_label_name(static_cast<RegionLabel>(l))) continue;
      for (std::uint32_t i : index)
        if (i < vertices && soup.labels[first + i] < 0) soup.labels[first + i] = l;
    }
  }

  [[noreturn]] void fail_labels(const std::string& what, const std::string& problem) const {
    throw FileError(path_, what + ": " + problem);
  }

  void add_lines(const tinygltf::Primitive& prim, const Eigen::Matrix4f& world, bool strip,
                 const std::string& what) {
    const std::vector<Eigen::Vector3f> p = positions(prim, world, what);
    const std::vector<std::uint32_t> index = checked_indices(prim, p.size(), what);
    const std::vector<Eigen::Vector3f> rgb = point_colors(prim, p.size(), what);
    const std::size_t step = strip ? 1 : 2;
    std::uint32_t last = 0;
    bool open = false;
    for (std::size_t s = 0; s + 1 < index.size(); s += step) {
      const std::uint32_t a = index[s], b = index[s + 1];
      if (!open || (a != last && p[a] != p[last])) start_strand(p[a], rgb, a);
      add_point(p[b], rgb, b);
      last = b;
      open = true;
    }
  }

  std::vector<Eigen::Vector3f> point_colors(const tinygltf::Primitive& prim, std::size_t count,
                                            const std::string& what) {
    const auto it = prim.attributes.find("COLOR_0");
    if (it == prim.attributes.end()) {
      colors_complete_ = false;
      return {};
    }
    reader_.count(it->second, what + " COLOR_0");  // checks that the accessor exists
    const std::size_t components =
        model_.accessors[static_cast<std::size_t>(it->second)].type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    const std::vector<float> c =
        reader_.floats(it->second, static_cast<int>(components), what + " COLOR_0");
    std::vector<Eigen::Vector3f> out(c.size() / components);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = Eigen::Vector3f(c[components * i], c[components * i + 1], c[components * i + 2])
                   .cwiseMax(0.f)
                   .cwiseMin(1.f);
    if (out.size() != count) colors_complete_ = false;
    return out;
  }

  void start_strand(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& rgb,
                    std::uint32_t i) {
    polylines_.emplace_back();
    add_point(p, rgb, i);
  }
  void add_point(const Eigen::Vector3f& p, const std::vector<Eigen::Vector3f>& rgb,
                 std::uint32_t i) {
    if (points_.size() >= kMaxElements) throw FileError(path_, "too many line points");
    polylines_.back().push_back(p);
    points_.push_back(i);
    if (i < rgb.size()) colors_.push_back(rgb[i]);
  }

  const tinygltf::Model& model_;
  const fs::path& path_;
  AccessorReader reader_;
  GltfGeometry out_;
  std::size_t triangle_number_ = 0;
  std::map<int, std::uint32_t> first_vertex_;  // POSITION accessor -> its first soup vertex
  std::vector<std::vector<Eigen::Vector3f>> polylines_;
  std::vector<std::uint32_t> points_;
  std::vector<Eigen::Vector3f> colors_;
  bool colors_complete_ = true;
};

std::vector<int> root_nodes(const tinygltf::Model& model) {
  if (!model.scenes.empty()) {
    const int s =
        model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
            ? model.defaultScene
            : 0;
    return model.scenes[static_cast<std::size_t>(s)].nodes;
  }
  std::vector<bool> child(model.nodes.size(), false);
  for (const auto& n : model.nodes)
    for (int c : n.children)
      if (c >= 0 && c < static_cast<int>(child.size())) child[static_cast<std::size_t>(c)] = true;
  std::vector<int> roots;
  for (std::size_t n = 0; n < child.size(); ++n)
    if (!child[n]) roots.push_back(static_cast<int>(n));
  return roots;
}

}  // namespace

GltfGeometry read_gltf_geometry(const fs::path& path) {
  const tinygltf::Model model = load_model(path);
  GeometryCollector collector(model, path);
  for (int node : root_nodes(model)) collector.visit(node, Eigen::Matrix4d::Identity(), 0);
  return collector.take();
}

MeshSoup read_gltf_triangles(const fs::path& path) {
  GltfGeometry g = read_gltf_geometry(path);
  if (g.triangles.triangles.empty())
    throw FileError(path, "no TRIANGLES primitive in the default scene (a mesh needs faces)");
  return std::move(g.triangles);
}

StrandSetData read_gltf_strands(const fs::path& path) {
  GltfGeometry g = read_gltf_geometry(path);
  if (g.strands.strand_count() == 0)
    throw FileError(path, "no LINES or LINE_STRIP primitive in the default scene (no strands)");
  return std::move(g.strands);
}

}  // namespace ss
