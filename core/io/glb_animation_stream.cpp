#include "core/io/glb_animation_stream.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/gltf_builder.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace ss {

namespace fs = std::filesystem;

namespace {

// The longest text a double takes in the JSON: every number the frames fill in is written as
// this until then, so the JSON of the opened writer is as long as the final one can be.
constexpr double kWidestNumber = -1.2345678901234567e-300;
constexpr std::uint32_t kJsonChunk = 0x4E4F534A, kBinChunk = 0x004E4942;

std::uint64_t align4(std::uint64_t n) {
  return (n + 3) & ~std::uint64_t(3);
}

std::string gigabytes(std::uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f GB", static_cast<double>(bytes) / 1e9);
  return text;
}

void check_layout(const fs::path& path, const AnimationFileLayout& layout) {
  if (layout.frames == 0) throw std::invalid_argument(path.string() + ": no frames to write");
  if (!std::isfinite(layout.frames_per_second) || layout.frames_per_second <= 0)
    throw std::invalid_argument(path.string() + ": the frame rate must be positive");
  if (!layout.strands || layout.strands->offsets.size() < 2 ||
      layout.strands->offsets.back() == 0 || layout.strands->segment_count() == 0)
    throw std::invalid_argument(path.string() + ": the strand layout has no segments");
}

class GlbAnimationStream final : public AnimationFileWriter {
 public:
  GlbAnimationStream(const fs::path& path, const Scene& scene, const SceneExportOptions& options,
                     const AnimationFileLayout& layout)
      : path_(path), layout_(layout), model_(gltf_build::new_model(options)) {
    check_layout(path, layout);
    points_ = layout.strands->offsets.back();
    gltf_build::BufferWriter buffers(model_);
    const std::vector<int> rigid = gltf_build::add_scene_nodes(
        model_, buffers, scene, options, layout.replaces, layout.rigid_nodes, summary_);
    build_animation(buffers, rigid);
    static_bin_ = std::move(model_.buffers[0].data);
    model_.buffers.clear();
    json_bytes_ = align4(json_text().size() + 1024);
    check_size();
    temp_ = std::make_unique<AtomicFile>(path);
    write_start();
  }

  void write_frame(const anim::RigidPose& pose, const StrandSetData& strands) override {
    if (frame_ >= layout_.frames)
      throw std::invalid_argument(path_.string() + ": more than the " +
                                  std::to_string(layout_.frames) + " frames announced");
    check_frame(pose, strands);
    fill_bounds(strands);
    const Eigen::Quaternionf q = pose.rotation.normalized();
    rotations_.insert(rotations_.end(), {q.x(), q.y(), q.z(), q.w()});
    translations_.insert(translations_.end(),
                         {pose.translation.x(), pose.translation.y(), pose.translation.z()});
    if (frame_ == 0 && head_node_ >= 0) {
      model_.nodes[head_node_].rotation = {q.x(), q.y(), q.z(), q.w()};
      model_.nodes[head_node_].translation = {pose.translation.x(), pose.translation.y(),
                                              pose.translation.z()};
    }
    char what[48];
    std::snprintf(what, sizeof(what), "frame %zu", frame_);
    temp_->write(strands.positions.data(), frame_bytes(), what);
    ++frame_;
  }

  ExportSummary finish() override {
    if (frame_ != layout_.frames)
      throw FileError(path_, std::to_string(frame_) + " of the " + std::to_string(layout_.frames) +
                                 " frames were written");
    temp_->write(rotations_.data(), rotations_.size() * sizeof(float), "the head rotations");
    temp_->write(translations_.data(), translations_.size() * sizeof(float),
                 "the head translations");
    const std::string json = json_text();
    if (json.size() > json_bytes_)
      throw FileError(path_, "the glTF JSON (" + std::to_string(json.size()) +
                                 " bytes) outgrew the " + std::to_string(json_bytes_) +
                                 " bytes reserved for it");
    temp_->write_at(20, json.data(), json.size(), "the glTF JSON");
    temp_->commit();
    summary_.animated_frames = layout_.frames;
    return summary_;
  }

 private:
  std::size_t frame_bytes() const { return points_ * 3 * sizeof(float); }

  // Everything but the frames' points and poses goes into the in-memory static data now; the
  // accessors of the frames and of the poses point past it, where the frames will stream.
  void build_animation(gltf_build::BufferWriter& buffers, const std::vector<int>& rigid) {
    const std::size_t frames = layout_.frames;
    std::vector<float> time(frames);
    for (std::size_t f = 0; f < frames; ++f)
      time[f] = static_cast<float>(static_cast<double>(f) / layout_.frames_per_second);
    const int times = buffers.floats(time, TINYGLTF_TYPE_SCALAR, 1, true);
    const StrandSetData& s = *layout_.strands;
    const int indices = buffers.indices(gltf_build::segment_indices(s));
    int colours = -1;
    if (s.colors.rows() == static_cast<Eigen::Index>(points_)) {
      std::vector<float> rgb(s.colors.data(), s.colors.data() + s.colors.size());
      colours = buffers.vec3(rgb, false);
    }
    std::vector<std::pair<int, int>> scale_keys(frames);  // input, output accessors per frame
    for (std::size_t f = 0; f < frames; ++f)
      scale_keys[f] = gltf_build::flipbook_scale_keys(buffers, time, f);

    frames_at_ = align4(buffers.size());
    const std::uint64_t poses_at = frames_at_ + frames * frame_bytes();
    for (std::size_t f = 0; f < frames; ++f) {
      positions_.push_back(buffers.floats_at(frames_at_ + f * frame_bytes(), frame_bytes(), points_,
                                             TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER));
      model_.accessors[positions_.back()].minValues.assign(3, kWidestNumber);
      model_.accessors[positions_.back()].maxValues.assign(3, kWidestNumber);
    }
    const int rotations = buffers.floats_at(poses_at, frames * 16, frames, TINYGLTF_TYPE_VEC4, 0);
    const int translations =
        buffers.floats_at(poses_at + frames * 16, frames * 12, frames, TINYGLTF_TYPE_VEC3, 0);
    bin_bytes_ = poses_at + frames * 28;

    tinygltf::Animation animation;
    animation.name = "Baked";
    if (!rigid.empty()) add_head(animation, rigid, times, rotations, translations);
    add_flipbook(animation, indices, colours, scale_keys);
    model_.animations.push_back(animation);
  }

  void add_head(tinygltf::Animation& animation, const std::vector<int>& rigid, int times,
                int rotations, int translations) {
    tinygltf::Node head;
    head.name = "Head motion";
    head.rotation.assign(4, kWidestNumber);  // frame 0's pose, known at the first frame
    head.translation.assign(3, kWidestNumber);
    model_.nodes.push_back(head);
    head_node_ = static_cast<int>(model_.nodes.size() - 1);
    model_.scenes[0].nodes.push_back(head_node_);
    for (int n : rigid) gltf_build::reparent(model_, n, head_node_);
    gltf_build::add_channel(animation,
                            gltf_build::add_sampler(animation, times, rotations, "LINEAR"),
                            head_node_, "rotation");
    gltf_build::add_channel(animation,
                            gltf_build::add_sampler(animation, times, translations, "LINEAR"),
                            head_node_, "translation");
  }

  void add_flipbook(tinygltf::Animation& animation, int indices, int colours,
                    const std::vector<std::pair<int, int>>& scale_keys) {
    tinygltf::Node group;
    group.name = layout_.strands_name + " frames";
    model_.nodes.push_back(group);
    const int group_node = static_cast<int>(model_.nodes.size() - 1);
    model_.scenes[0].nodes.push_back(group_node);
    for (std::size_t f = 0; f < layout_.frames; ++f) {
      char name[96];
      std::snprintf(name, sizeof(name), "%s frame %04zu", layout_.strands_name.c_str(), f);
      tinygltf::Primitive p;
      p.mode = TINYGLTF_MODE_LINE;
      p.attributes["POSITION"] = positions_[f];
      if (colours >= 0) p.attributes["COLOR_0"] = colours;
      p.indices = indices;
      tinygltf::Mesh mesh;
      mesh.name = name;
      mesh.primitives.push_back(p);
      model_.meshes.push_back(mesh);
      tinygltf::Node node;
      node.name = name;
      node.mesh = static_cast<int>(model_.meshes.size() - 1);
      // Visible in frame f only; at rest (no animation playing) frame 0 shows.
      if (f > 0) node.scale = {0, 0, 0};
      model_.nodes.push_back(node);
      const int n = static_cast<int>(model_.nodes.size() - 1);
      model_.nodes[group_node].children.push_back(n);
      const int sampler =
          gltf_build::add_sampler(animation, scale_keys[f].first, scale_keys[f].second, "STEP");
      gltf_build::add_channel(animation, sampler, n, "scale");
    }
    ++summary_.strand_sets;
    summary_.segments += layout_.strands->segment_count();
  }

  void check_size() const {
    const std::uint64_t total =
        glb_animation_bytes(json_bytes_, static_bin_.size(), layout_.frames, points_);
    if (total > kGlbMaxBytes)
      throw FileError(path_, std::to_string(layout_.frames) + " frames of " +
                                 std::to_string(points_) + " points take " + gigabytes(total) +
                                 " (" + std::to_string(total) +
                                 " bytes) and GLB holds at most 4 GiB (4294967295 bytes); write "
                                 ".usda or a folder of frame files instead, or fewer frames");
  }

  // The JSON with the one buffer (the BIN chunk), compact.
  std::string json_text() const {
    std::ostringstream out;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&model_, out, false, false))
      throw FileError(path_, "tinygltf could not serialise the scene");
    nlohmann::json j = nlohmann::json::parse(out.str());
    j["buffers"] = nlohmann::json::array({{{"byteLength", bin_bytes_}}});
    return j.dump();
  }

  // The GLB header, the JSON chunk as spaces, the BIN chunk's header and its static data.
  void write_start() {
    const std::uint64_t total =
        glb_animation_bytes(json_bytes_, static_bin_.size(), layout_.frames, points_);
    const std::uint32_t header[5] = {0x46546C67u, 2u, static_cast<std::uint32_t>(total),
                                     static_cast<std::uint32_t>(json_bytes_), kJsonChunk};
    temp_->write(header, sizeof(header), "the GLB header");
    const std::string spaces(json_bytes_, ' ');
    temp_->write(spaces.data(), spaces.size(), "the glTF JSON");
    const std::uint32_t bin[2] = {static_cast<std::uint32_t>(align4(bin_bytes_)), kBinChunk};
    temp_->write(bin, sizeof(bin), "the BIN chunk");
    static_bin_.resize(frames_at_, 0);
    temp_->write(static_bin_.data(), static_bin_.size(), "the scene's meshes");
    static_bin_ = {};
  }

  void check_frame(const anim::RigidPose& pose, const StrandSetData& strands) const {
    const std::string frame = path_.string() + ": frame " + std::to_string(frame_);
    if (strands.offsets != layout_.strands->offsets ||
        strands.positions.rows() != static_cast<Eigen::Index>(points_))
      throw std::invalid_argument(frame + " has another strand layout than the first");
    if (!strands.positions.allFinite())
      throw std::invalid_argument(frame + " has non-finite points");
    if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite())
      throw std::invalid_argument(frame + " has a non-finite pose");
  }

  void fill_bounds(const StrandSetData& strands) {
    tinygltf::Accessor& a = model_.accessors[positions_[frame_]];
    const Eigen::RowVector3f lo = strands.positions.colwise().minCoeff();
    const Eigen::RowVector3f hi = strands.positions.colwise().maxCoeff();
    a.minValues = {lo.x(), lo.y(), lo.z()};
    a.maxValues = {hi.x(), hi.y(), hi.z()};
  }

  fs::path path_;
  AnimationFileLayout layout_;
  tinygltf::Model model_;
  ExportSummary summary_;
  std::size_t points_ = 0, frame_ = 0;
  std::vector<unsigned char> static_bin_;
  std::uint64_t frames_at_ = 0, bin_bytes_ = 0, json_bytes_ = 0;  // byte offsets and sizes
  std::vector<int> positions_;                                    // POSITION accessor of each frame
  int head_node_ = -1;
  std::vector<float> rotations_, translations_;  // x y z w and x y z per frame written
  std::unique_ptr<AtomicFile> temp_;
};

}  // namespace

std::uint64_t glb_animation_bytes(std::uint64_t json_bytes, std::uint64_t static_bytes,
                                  std::uint64_t frames, std::uint64_t points) {
  const std::uint64_t bin = align4(static_bytes) + frames * (points * 12 + 28);
  return 12 + 8 + align4(json_bytes) + 8 + align4(bin);
}

std::unique_ptr<AnimationFileWriter> open_glb_animation(const fs::path& path, const Scene& scene,
                                                        const SceneExportOptions& options,
                                                        const AnimationFileLayout& layout) {
  return std::make_unique<GlbAnimationStream>(path, scene, options, layout);
}

}  // namespace ss
