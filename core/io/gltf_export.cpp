#include "core/io/gltf_export.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace ss {

namespace {

// Appends typed data to the single buffer, 4-byte aligned as accessors require, and returns the
// accessor describing it.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  int vec3(const std::vector<float>& xyz, bool with_bounds) {
    const int view = add_view(xyz.data(), xyz.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_VEC3;
    a.count = xyz.size() / 3;
    if (with_bounds) {
      a.minValues.assign(3, std::numeric_limits<double>::infinity());
      a.maxValues.assign(3, -std::numeric_limits<double>::infinity());
      for (std::size_t i = 0; i < xyz.size(); ++i) {
        a.minValues[i % 3] = std::min(a.minValues[i % 3], static_cast<double>(xyz[i]));
        a.maxValues[i % 3] = std::max(a.maxValues[i % 3], static_cast<double>(xyz[i]));
      }
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  // Float data of `type` (TINYGLTF_TYPE_SCALAR, VEC3, VEC4) outside any vertex buffer target, as
  // animation samplers need; min and max are written for scalar inputs.
  int floats(const std::vector<float>& values, int type, int components, bool with_bounds) {
    const int view = add_view(values.data(), values.size() * sizeof(float), 0);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = values.size() / static_cast<std::size_t>(components);
    if (with_bounds && !values.empty()) {
      a.minValues = {*std::min_element(values.begin(), values.end())};
      a.maxValues = {*std::max_element(values.begin(), values.end())};
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  // One float per vertex, as an application-specific vertex attribute ("_REGION").
  int vertex_scalars(const std::vector<float>& values) {
    const int view =
        add_view(values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = values.size();
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  int indices(const std::vector<std::uint32_t>& index) {
    const int view = add_view(index.data(), index.size() * sizeof(std::uint32_t),
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = index.size();
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

 private:
  int add_view(const void* data, std::size_t bytes, int target) {
    auto& buffer = model_.buffers[0].data;
    while (buffer.size() % 4) buffer.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buffer.size();
    v.byteLength = bytes;
    if (target) v.target = target;
    buffer.resize(buffer.size() + bytes);
    std::memcpy(buffer.data() + v.byteOffset, data, bytes);
    model_.bufferViews.push_back(v);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  tinygltf::Model& model_;
};

std::vector<double> column_major(const Eigen::Matrix4d& m) {
  return std::vector<double>(m.data(), m.data() + 16);
}

int add_node(tinygltf::Model& model, const std::string& name, const Eigen::Matrix4d& world) {
  tinygltf::Node n;
  n.name = name;
  if (!world.isIdentity()) n.matrix = column_major(world);
  model.nodes.push_back(n);
  model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));
  return static_cast<int>(model.nodes.size() - 1);
}

std::vector<std::uint32_t> segment_indices(const StrandSetData& strands) {
  std::vector<std::uint32_t> index;
  index.reserve(strands.segment_count() * 2);
  for (std::size_t s = 0; s < strands.strand_count(); ++s)
    for (std::uint32_t i = strands.offsets[s]; i + 1 < strands.offsets[s + 1]; ++i)
      index.insert(index.end(), {i, i + 1});
  return index;
}

// One LINES mesh of the strands; `indices` is the accessor of their segment indices (shared by
// the frames of an animation). Returns the mesh index.
int add_lines_mesh(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
                   const StrandSetData& strands, int indices) {
  std::vector<float> xyz(strands.positions.data(),
                         strands.positions.data() + strands.positions.size());
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_LINE;
  p.attributes["POSITION"] = buffers.vec3(xyz, true);
  if (strands.colors.rows() == strands.positions.rows() && strands.colors.rows() > 0) {
    std::vector<float> rgb(strands.colors.data(), strands.colors.data() + strands.colors.size());
    p.attributes["COLOR_0"] = buffers.vec3(rgb, false);
  }
  p.indices = indices;
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(p);
  model.meshes.push_back(mesh);
  return static_cast<int>(model.meshes.size() - 1);
}

// Lines need two points: an empty set, or strands of one point, are left out, and said.
void note_unwritable_strands(const std::string& name, const StrandSetData& strands,
                             GltfExportSummary& summary) {
  std::size_t single = 0;
  for (std::size_t s = 0; s < strands.strand_count(); ++s) single += strands.strand_size(s) < 2;
  if (strands.strand_count() == 0)
    summary.notes.push_back("strand set '" + name + "' is empty: left out");
  else if (single > 0)
    summary.notes.push_back("strand set '" + name + "': " + std::to_string(single) +
                            " strands of one point have no segment: left out");
}

void add_lines(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
               const StrandSetData& strands, const Eigen::Matrix4d& world,
               GltfExportSummary& summary) {
  const std::vector<std::uint32_t> index = segment_indices(strands);
  note_unwritable_strands(name, strands, summary);
  if (index.empty()) return;
  const int mesh = add_lines_mesh(model, buffers, name, strands, buffers.indices(index));
  model.nodes[add_node(model, name, world)].mesh = mesh;
  ++summary.strand_sets;
  summary.segments += index.size() / 2;
}

// The triangle indices of each region (label -1: the whole mesh, for a mesh without labels), so a
// labelled mesh becomes one primitive per region, as Blender shows material slots.
std::map<int, std::vector<std::uint32_t>> region_triangles(
    const MeshData& data, const std::vector<std::uint32_t>& index) {
  std::map<int, std::vector<std::uint32_t>> out;
  const std::vector<std::uint8_t> labels = data.face_labels();
  if (labels.size() * 3 != index.size()) {
    out[-1] = index;
    return out;
  }
  for (std::size_t f = 0; f < labels.size(); ++f)
    out[labels[f]].insert(out[labels[f]].end(), index.begin() + 3 * f, index.begin() + 3 * f + 3);
  return out;
}

// The material named after a region, in its display colour; one per region in the file.
int region_material(tinygltf::Model& model, RegionLabel label) {
  const std::string name = region_label_name(label);
  for (std::size_t i = 0; i < model.materials.size(); ++i)
    if (model.materials[i].name == name) return static_cast<int>(i);
  tinygltf::Material material;
  material.name = name;
  const auto c = region_label_color(label);
  material.pbrMetallicRoughness.baseColorFactor = {c[0], c[1], c[2], 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(material);
  return static_cast<int>(model.materials.size() - 1);
}

void add_mesh(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
              const MeshData& data, const Eigen::Matrix4d& world, GltfExportSummary& summary) {
  const TriMesh& m = data.mesh;
  std::vector<float> xyz, normals;
  xyz.reserve(m.n_vertices() * 3);
  normals.reserve(m.n_vertices() * 3);
  for (auto v : m.vertices()) {
    const auto p = m.point(v);
    xyz.insert(xyz.end(), {p[0], p[1], p[2]});
    auto n = m.has_vertex_normals() ? m.normal(v) : TriMesh::Normal(0, 1, 0);
    const float len = n.norm();
    if (!(len > 0.f) || !std::isfinite(len))
      n = TriMesh::Normal(0, 1, 0);
    else
      n /= len;
    normals.insert(normals.end(), {n[0], n[1], n[2]});
  }
  std::vector<std::uint32_t> index;
  index.reserve(m.n_faces() * 3);
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) index.push_back(static_cast<std::uint32_t>(v.idx()));
  if (index.empty()) return;
  tinygltf::Mesh mesh;
  mesh.name = name;
  const int position = buffers.vec3(xyz, true), normal = buffers.vec3(normals, false);
  // The labels per vertex as well, so that a vertex between regions reads back as it was.
  const int region =
      data.has_labels()
          ? buffers.vertex_scalars(std::vector<float>(data.labels.begin(), data.labels.end()))
          : -1;
  for (const auto& [label, faces] : region_triangles(data, index)) {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.attributes["POSITION"] = position;
    p.attributes["NORMAL"] = normal;
    if (region >= 0) p.attributes["_REGION"] = region;
    p.indices = buffers.indices(faces);
    if (label >= 0) p.material = region_material(model, static_cast<RegionLabel>(label));
    mesh.primitives.push_back(p);
  }
  model.meshes.push_back(mesh);
  model.nodes[add_node(model, name, world)].mesh = static_cast<int>(model.meshes.size() - 1);
  ++summary.meshes;
  summary.triangles += index.size() / 3;
}

void add_cameras(tinygltf::Model& model, const CameraRigData& rig, const Eigen::Matrix4d& world,
                 GltfExportSummary& summary) {
  bool offset_noted = false;
  for (const Camera& c : rig.cameras) {
    if (c.width <= 0 || c.height <= 0 || !(c.fy > 0)) continue;
    tinygltf::Camera cam;
    cam.name = c.name;
    cam.type = "perspective";
    cam.perspective.yfov = 2.0 * std::atan(0.5 * c.height / c.fy);
    cam.perspective.aspectRatio = static_cast<double>(c.width) / c.height;
    cam.perspective.znear = 0.01;
    cam.perspective.zfar = 100.0;
    model.cameras.push_back(cam);
    // COLMAP looks down +z with y down; glTF down -z with y up: turn 180° about x.
    Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
    pose.topLeftCorner<3, 3>() = c.rotation.normalized().toRotationMatrix().transpose() *
                                 Eigen::Vector3d(1, -1, -1).asDiagonal();
    pose.topRightCorner<3, 1>() = c.center();
    const int node = add_node(model, c.name, world * pose);
    model.nodes[node].camera = static_cast<int>(model.cameras.size() - 1);
    ++summary.cameras;
    const bool centred =
        std::abs(c.cx - 0.5 * c.width) < 0.5 && std::abs(c.cy - 0.5 * c.height) < 0.5;
    const bool square = std::abs(c.fx - c.fy) <= 1e-6 * c.fy;
    if ((!centred || !square || !c.distortion.empty()) && !offset_noted) {
      summary.notes.push_back(
          "glTF cameras hold no principal point offset, aspect of pixels or lens distortion; "
          "cameras keep their field of view and pose only");
      offset_noted = true;
    }
  }
}

// Moves a root node of the scene under `parent`.
void reparent(tinygltf::Model& model, int node, int parent) {
  auto& roots = model.scenes[0].nodes;
  roots.erase(std::remove(roots.begin(), roots.end(), node), roots.end());
  model.nodes[parent].children.push_back(node);
}

int add_sampler(tinygltf::Model& model, tinygltf::Animation& animation, BufferWriter& buffers,
                int times, const std::vector<float>& values, int type, int components,
                const char* interpolation) {
  tinygltf::AnimationSampler sampler;
  sampler.input = times;
  sampler.output = buffers.floats(values, type, components, false);
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  (void)model;
  return static_cast<int>(animation.samplers.size() - 1);
}

void add_channel(tinygltf::Animation& animation, int sampler, int node, const char* path) {
  tinygltf::AnimationChannel channel;
  channel.sampler = sampler;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

void check_animation(const GltfAnimation& a) {
  const std::size_t frames = a.rotations.size();
  if (frames == 0) throw std::invalid_argument("glTF animation: no frames");
  if (a.translations.size() != frames)
    throw std::invalid_argument("glTF animation: rotations and translations differ in length");
  if (!a.strand_frames.empty() && a.strand_frames.size() != frames)
    throw std::invalid_argument("glTF animation: strand frames and poses differ in length");
  if (!std::isfinite(a.frames_per_second) || a.frames_per_second <= 0)
    throw std::invalid_argument("glTF animation: the frame rate must be positive");
  for (std::size_t f = 0; f < frames; ++f)
    if (!a.rotations[f].coeffs().allFinite() || !a.translations[f].allFinite())
      throw std::invalid_argument("glTF animation: frame " + std::to_string(f) +
                                  " has a non-finite pose");
  for (std::size_t f = 0; f < a.strand_frames.size(); ++f) {
    const auto& s = a.strand_frames[f];
    if (!s || s->offsets != a.strand_frames[0]->offsets || !s->positions.allFinite())
      throw std::invalid_argument("glTF animation: strand frame " + std::to_string(f) +
                                  " is missing, has another layout or non-finite points");
  }
}

void add_animation(tinygltf::Model& model, BufferWriter& buffers, const GltfAnimation& a,
                   const std::vector<int>& rigid, GltfExportSummary& summary) {
  const std::size_t frames = a.rotations.size();
  std::vector<float> time(frames);
  for (std::size_t f = 0; f < frames; ++f)
    time[f] = static_cast<float>(static_cast<double>(f) / a.frames_per_second);
  const int times = buffers.floats(time, TINYGLTF_TYPE_SCALAR, 1, true);
  tinygltf::Animation animation;
  animation.name = "Baked";

  if (!rigid.empty()) {
    tinygltf::Node head;
    head.name = "Head motion";
    head.rotation = {a.rotations[0].x(), a.rotations[0].y(), a.rotations[0].z(),
                     a.rotations[0].w()};
    head.translation = {a.translations[0].x(), a.translations[0].y(), a.translations[0].z()};
    model.nodes.push_back(head);
    const int head_node = static_cast<int>(model.nodes.size() - 1);
    model.scenes[0].nodes.push_back(head_node);
    for (int n : rigid) reparent(model, n, head_node);
    std::vector<float> q, t;
    for (std::size_t f = 0; f < frames; ++f) {
      const Eigen::Quaternionf r = a.rotations[f].normalized();
      q.insert(q.end(), {r.x(), r.y(), r.z(), r.w()});
      t.insert(t.end(), {a.translations[f].x(), a.translations[f].y(), a.translations[f].z()});
    }
    add_channel(animation,
                add_sampler(model, animation, buffers, times, q, TINYGLTF_TYPE_VEC4, 4, "LINEAR"),
                head_node, "rotation");
    add_channel(animation,
                add_sampler(model, animation, buffers, times, t, TINYGLTF_TYPE_VEC3, 3, "LINEAR"),
                head_node, "translation");
  }

  if (!a.strand_frames.empty()) {
    const std::vector<std::uint32_t> index = segment_indices(*a.strand_frames[0]);
    if (!index.empty()) {
      const int indices = buffers.indices(index);
      tinygltf::Node group;
      group.name = a.strands_name + " frames";
      model.nodes.push_back(group);
      const int group_node = static_cast<int>(model.nodes.size() - 1);
      model.scenes[0].nodes.push_back(group_node);
      for (std::size_t f = 0; f < frames; ++f) {
        char name[96];
        std::snprintf(name, sizeof(name), "%s frame %04zu", a.strands_name.c_str(), f);
        tinygltf::Node node;
        node.name = name;
        node.mesh = add_lines_mesh(model, buffers, name, *a.strand_frames[f], indices);
        // Visible in frame f only; at rest (no animation playing) frame 0 shows.
        if (f > 0) node.scale = {0, 0, 0};
        model.nodes.push_back(node);
        const int n = static_cast<int>(model.nodes.size() - 1);
        model.nodes[group_node].children.push_back(n);
        std::vector<float> key_times, scales;
        auto key = [&](std::size_t frame, float s) {
          key_times.push_back(time[frame]);
          scales.insert(scales.end(), {s, s, s});
        };
        if (f > 0) key(0, 0.f);
        key(f, 1.f);
        if (f + 1 < frames) key(f + 1, 0.f);
        const int input = buffers.floats(key_times, TINYGLTF_TYPE_SCALAR, 1, true);
        add_channel(
            animation,
            add_sampler(model, animation, buffers, input, scales, TINYGLTF_TYPE_VEC3, 3, "STEP"), n,
            "scale");
      }
      ++summary.strand_sets;
      summary.segments += index.size() / 2;
    }
  }
  model.animations.push_back(animation);
  summary.animated_frames = frames;
}

}  // namespace

GltfExportSummary write_gltf(const fs::path& path, const Scene& scene,
                             const GltfExportOptions& options, const GltfAnimation* animation) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb" && ext != ".gltf")
    throw FileError(path, "glTF export needs a .glb or .gltf file name");
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Strand Studio";
  model.asset.extras =
      tinygltf::Value(tinygltf::Value::Object{{"preset", tinygltf::Value(options.preset.name)},
                                              {"units", tinygltf::Value(std::string("metres"))},
                                              {"up", tinygltf::Value(std::string("y"))}});
  model.scenes.emplace_back();
  model.defaultScene = 0;
  BufferWriter buffers(model);
  GltfExportSummary summary;
  if (animation) check_animation(*animation);
  std::vector<int> rigid;  // glTF nodes of the animation's rigid scene nodes
  for (NodeId id : exported_nodes(scene, options)) {
    const Node& node = *scene.find(id);
    if (animation && id == animation->replaces && !animation->strand_frames.empty()) continue;
    const Eigen::Matrix4d world = scene.world_matrix(id).cast<double>();
    const std::size_t nodes_before = model.nodes.size();
    if (auto mesh = node.as<MeshData>(); mesh && options.meshes) {
      add_mesh(model, buffers, node.name, *mesh, world, summary);
      if (animation && model.nodes.size() > nodes_before &&
          std::find(animation->rigid_nodes.begin(), animation->rigid_nodes.end(), id) !=
              animation->rigid_nodes.end())
        rigid.push_back(static_cast<int>(nodes_before));
    } else if (auto strands = node.as<StrandSetData>(); strands && options.strands)
      add_lines(model, buffers, node.name, *strands, world, summary);
    else if (auto guides = node.as<GuideSetData>(); guides && options.guides)
      add_lines(model, buffers, node.name, guides->curves, world, summary);
    else if (auto rig = node.as<CameraRigData>(); rig && options.cameras)
      add_cameras(model, *rig, world, summary);
  }
  if (animation) add_animation(model, buffers, *animation, rigid, summary);
  if (model.nodes.empty())
    throw FileError(path, "nothing to export: no visible mesh, strands or camera");
  if (model.buffers[0].data.empty()) model.buffers.clear();
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, ext == ".gltf", ext == ".glb"))
    throw FileError(path, "tinygltf could not serialise the scene");
  write_file_atomic(path, out.str());
  return summary;
}

}  // namespace ss
