#pragma once
// Internal to core/io: the pieces of a glTF model that write_gltf and the streaming GLB
// animation writer share (buffer views and accessors, scene nodes, meshes, strand LINES, cameras,
// the asset header), so both lay files out alike. Not for use outside the glTF writers.
#include "core/io/export_options.hpp"
#include "core/scene/scene.hpp"

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ss::gltf_build {

// Appends typed data to the model's single buffer (buffers[0]), 4-byte aligned as accessors
// require, and returns the accessor describing it. view_at describes bytes that live beyond the
// in-memory buffer (the streaming writer's frames), so nothing is copied for them.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model);

  // VEC3 floats (x y z x y z ...); with_bounds writes min and max as POSITION needs.
  int vec3(const std::vector<float>& xyz, bool with_bounds);
  // Float data of `type` (TINYGLTF_TYPE_SCALAR, VEC3, VEC4) outside any vertex buffer target, as
  // animation samplers need; min and max are written for scalar inputs.
  int floats(const std::vector<float>& values, int type, int components, bool with_bounds);
  // Unsigned 32-bit element indices.
  int indices(const std::vector<std::uint32_t>& index);
  // One float per vertex, as an application-specific vertex attribute ("_REGION").
  int vertex_scalars(const std::vector<float>& values);
  // A float accessor of `count` elements over `bytes` at `offset` of the buffer, which the caller
  // writes itself; target 0 for none.
  int floats_at(std::size_t offset, std::size_t bytes, std::size_t count, int type, int target);
  // Bytes in the in-memory buffer so far.
  std::size_t size() const;

 private:
  int add_view(const void* data, std::size_t bytes, int target);
  int add_accessor(int view, int component_type, int type, std::size_t count);

  tinygltf::Model& model_;
};

// An empty model: asset version 2.0, generator, the preset in the asset's extras, one scene.
tinygltf::Model new_model(const SceneExportOptions& options);

// Adds a root node with `world` as its matrix (none when identity); returns its index.
int add_node(tinygltf::Model& model, const std::string& name, const Eigen::Matrix4d& world);

// Two indices per segment, point indices of `strands`.
std::vector<std::uint32_t> segment_indices(const StrandSetData& strands);

// One LINES mesh of the strands; `indices` is the accessor of their segment indices (shared by
// the frames of an animation). Returns the mesh index.
int add_lines_mesh(tinygltf::Model& model, BufferWriter& buffers, const std::string& name,
                   const StrandSetData& strands, int indices);

// Moves a root node of the scene under `parent`.
void reparent(tinygltf::Model& model, int node, int parent);

// Adds a channel animating `path` ("rotation", "translation", "scale") of `node`.
void add_channel(tinygltf::Animation& animation, int sampler, int node, const char* path);

// The STEP keys that show flipbook frame f of `time.size()` frames: scale 0 before it (from
// frame 0), 1 during it, 0 after it. Returns the accessors of the key times and of the scales.
std::pair<int, int> flipbook_scale_keys(BufferWriter& buffers, const std::vector<float>& time,
                                        std::size_t f);

// Adds a sampler from the accessors `input` (times) and `output`; returns its index.
int add_sampler(tinygltf::Animation& animation, int input, int output, const char* interpolation);

// Writes the exported nodes of the scene (meshes, strand and guide sets, cameras, as `options`
// filters them) at their world transform, skipping `skip` (0: none). Returns the glTF nodes of
// the meshes listed in `rigid` (the nodes an animation moves with the head).
std::vector<int> add_scene_nodes(tinygltf::Model& model, BufferWriter& buffers, const Scene& scene,
                                 const SceneExportOptions& options, NodeId skip,
                                 const std::vector<NodeId>& rigid, ExportSummary& summary);

}  // namespace ss::gltf_build
