#include "core/io/gltf_export.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/gltf_builder.hpp"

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

using gltf_build::add_channel;
using gltf_build::BufferWriter;
using gltf_build::reparent;

// A sampler whose output accessor holds `values`.
int add_sampler(tinygltf::Animation& animation, BufferWriter& buffers, int times,
                const std::vector<float>& values, int type, int components,
                const char* interpolation) {
  const int output = buffers.floats(values, type, components, false);
  return gltf_build::add_sampler(animation, times, output, interpolation);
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
                add_sampler(animation, buffers, times, q, TINYGLTF_TYPE_VEC4, 4, "LINEAR"),
                head_node, "rotation");
    add_channel(animation,
                add_sampler(animation, buffers, times, t, TINYGLTF_TYPE_VEC3, 3, "LINEAR"),
                head_node, "translation");
  }

  if (!a.strand_frames.empty()) {
    const std::vector<std::uint32_t> index = gltf_build::segment_indices(*a.strand_frames[0]);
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
        node.mesh = gltf_build::add_lines_mesh(model, buffers, name, *a.strand_frames[f], indices);
        // Visible in frame f only; at rest (no animation playing) frame 0 shows.
        if (f > 0) node.scale = {0, 0, 0};
        model.nodes.push_back(node);
        const int n = static_cast<int>(model.nodes.size() - 1);
        model.nodes[group_node].children.push_back(n);
        const auto [input, output] = gltf_build::flipbook_scale_keys(buffers, time, f);
        add_channel(animation, gltf_build::add_sampler(animation, input, output, "STEP"), n,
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
  tinygltf::Model model = gltf_build::new_model(options);
  BufferWriter buffers(model);
  GltfExportSummary summary;
  if (animation) check_animation(*animation);
  // glTF nodes of the animation's rigid scene nodes; the node the strand frames replace is left
  // out.
  const NodeId skip = animation && !animation->strand_frames.empty() ? animation->replaces : 0;
  const std::vector<int> rigid = gltf_build::add_scene_nodes(
      model, buffers, scene, options, skip,
      animation ? animation->rigid_nodes : std::vector<NodeId>{}, summary);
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
