#include "core/io/gltf_builder.hpp"
#include "core/io/text_words.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

namespace ss::gltf_build {

BufferWriter::BufferWriter(tinygltf::Model& model) : model_(model) {
  model_.buffers.emplace_back();
}

int BufferWriter::vec3(const std::vector<float>& xyz, bool with_bounds) {
  const int view = add_view(xyz.data(), xyz.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  const int a =
      add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, xyz.size() / 3);
  if (with_bounds) {
    tinygltf::Accessor& acc = model_.accessors[a];
    acc.minValues.assign(3, std::numeric_limits<double>::infinity());
    acc.maxValues.assign(3, -std::numeric_limits<double>::infinity());
    for (std::size_t i = 0; i < xyz.size(); ++i) {
      acc.minValues[i % 3] = std::min(acc.minValues[i % 3], static_cast<double>(xyz[i]));
      acc.maxValues[i % 3] = std::max(acc.maxValues[i % 3], static_cast<double>(xyz[i]));
    }
  }
  return a;
}

int BufferWriter::floats(const std::vector<float>& values, int type, int components,
                         bool with_bounds) {
  const int view = add_view(values.data(), values.size() * sizeof(float), 0);
  const int a = add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, type,
                             values.size() / static_cast<std::size_t>(components));
  if (with_bounds && !values.empty()) {
    model_.accessors[a].minValues = {*std::min_element(values.begin(), values.end())};
    model_.accessors[a].maxValues = {*std::max_element(values.begin(), values.end())};
  }
  return a;
}

int BufferWriter::indices(const std::vector<std::uint32_t>& index) {
  const int view = add_view(index.data(), index.size() * sizeof(std::uint32_t),
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  return add_accessor(view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                      index.size());
}

int BufferWriter::vertex_scalars(const std::vector<float>& values) {
  const int view =
      add_view(values.data(), values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  return add_accessor(view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, values.size());
}

int BufferWriter::floats_at(std::size_t offset, std::size_t bytes, std::size_t count, int type,
                            int target) {
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = offset;
  v.byteLength = bytes;
  if (target) v.target = target;
  model_.bufferViews.push_back(v);
  return add_accessor(static_cast<int>(model_.bufferViews.size() - 1),
                      TINYGLTF_COMPONENT_TYPE_FLOAT, type, count);
}

std::size_t BufferWriter::size() const {
  return model_.buffers[0].data.size();
}

int BufferWriter::add_view(const void* data, std::size_t bytes, int target) {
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

int BufferWriter::add_accessor(int view, int component_type, int type, std::size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component_type;
  a.type = type;
  a.count = count;
  model_.accessors.push_back(a);
  return static_cast<int>(model_.accessors.size() - 1);
}

tinygltf::Model new_model(const SceneExportOptions& options) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "Strand Studio";
  model.asset.extras =
      tinygltf::Value(tinygltf::Value::Object{{"preset", tinygltf::Value(options.preset.name)},
                                              {"units", tinygltf::Value(std::string("metres"))},
                                              {"up", tinygltf::Value(std::string("y"))}});
  model.scenes.emplace_back();
  model.defaultScene = 0;
  return model;
}

namespace {

std::vector<double> column_major(const Eigen::Matrix4d& m) {
  return std::vector<double>(m.data(), m.data() + 16);
}

// Lines need two points: an empty set, or strands of one point, are left out, and said.
void note_unwritable_strands(const std::string& name, const StrandSetData& strands,
                             ExportSummary& summary) {
  std::size_t single = 0;
  for (std::size_t s = 0; s < strands.strand_count(); ++s) single += strands.strand_size(s) < 2;
  if (strands.strand_count() == 0)
    summary.notes.push_back("strand set " + quote_token(name) + " is empty: left out");
  else if (single > 0)
    summary.notes.push_back("strand set " + quote_token(name) + ": " + std::to_string(single) +
                            " strands of one point have no segment: left out");
}

void add_lines(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
               const StrandSetData& strands, const Eigen::Matrix4d& world, ExportSummary& summary) {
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

// Positions and unit normals of the mesh's vertices, x y z x y z ...
void vertex_arrays(const TriMesh& m, std::vector<float>& xyz, std::vector<float>& normals) {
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
}

void add_mesh(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
              const MeshData& data, const Eigen::Matrix4d& world, ExportSummary& summary) {
  const TriMesh& m = data.mesh;
  std::vector<float> xyz, normals;
  vertex_arrays(m, xyz, normals);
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
                 ExportSummary& summary) {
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

}  // namespace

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

void reparent(tinygltf::Model& model, int node, int parent) {
  auto& roots = model.scenes[0].nodes;
  roots.erase(std::remove(roots.begin(), roots.end(), node), roots.end());
  model.nodes[parent].children.push_back(node);
}

void add_channel(tinygltf::Animation& animation, int sampler, int node, const char* path) {
  tinygltf::AnimationChannel channel;
  channel.sampler = sampler;
  channel.target_node = node;
  channel.target_path = path;
  animation.channels.push_back(channel);
}

int add_sampler(tinygltf::Animation& animation, int input, int output, const char* interpolation) {
  tinygltf::AnimationSampler sampler;
  sampler.input = input;
  sampler.output = output;
  sampler.interpolation = interpolation;
  animation.samplers.push_back(sampler);
  return static_cast<int>(animation.samplers.size() - 1);
}

std::vector<int> add_scene_nodes(tinygltf::Model& model, BufferWriter& buffers, const Scene& scene,
                                 const SceneExportOptions& options, NodeId skip,
                                 const std::vector<NodeId>& rigid, ExportSummary& summary) {
  std::vector<int> moved;
  for (NodeId id : exported_nodes(scene, options)) {
    if (skip && id == skip) continue;
    const Node& node = *scene.find(id);
    const Eigen::Matrix4d world = scene.world_matrix(id).cast<double>();
    const std::size_t nodes_before = model.nodes.size();
    if (auto mesh = node.as<MeshData>(); mesh && options.meshes) {
      add_mesh(model, buffers, node.name, *mesh, world, summary);
      if (model.nodes.size() > nodes_before &&
          std::find(rigid.begin(), rigid.end(), id) != rigid.end())
        moved.push_back(static_cast<int>(nodes_before));
    } else if (auto strands = node.as<StrandSetData>(); strands && options.strands)
      add_lines(model, buffers, node.name, *strands, world, summary);
    else if (auto guides = node.as<GuideSetData>(); guides && options.guides)
      add_lines(model, buffers, node.name, guides->curves, world, summary);
    else if (auto rig = node.as<CameraRigData>(); rig && options.cameras)
      add_cameras(model, *rig, world, summary);
  }
  return moved;
}

std::pair<int, int> flipbook_scale_keys(BufferWriter& buffers, const std::vector<float>& time,
                                        std::size_t f) {
  std::vector<float> key_times, scales;
  auto key = [&](std::size_t frame, float s) {
    key_times.push_back(time[frame]);
    scales.insert(scales.end(), {s, s, s});
  };
  if (f > 0) key(0, 0.f);
  key(f, 1.f);
  if (f + 1 < time.size()) key(f + 1, 0.f);
  const int input = buffers.floats(key_times, TINYGLTF_TYPE_SCALAR, 1, true);
  return {input, buffers.floats(scales, TINYGLTF_TYPE_VEC3, 3, false)};
}

}  // namespace ss::gltf_build
