#pragma once
// One file for a whole baked animation, written frame by frame as the simulation makes them, so
// a long bake never holds every frame in memory: GLB (a flipbook of strand frames and an animated
// head node, as write_gltf lays out a BakedAnimation) or USD text (time samples of the strand
// points and of the head's transform).
#include "core/anim/rigid_pose.hpp"
#include "core/io/export_options.hpp"
#include "core/scene/baked_animation.hpp"
#include "core/scene/scene.hpp"

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace ss {

// What is known before the first frame.
struct AnimationFileLayout {
  std::size_t frames = 0;  // exactly this many frames will be written
  double frames_per_second = 30.0;
  std::vector<NodeId> rigid_nodes;  // scene nodes moved by the pose (world' = pose * world)
  NodeId replaces = 0;              // scene node the strand frames stand for (not written at rest)
  std::string strands_name = "Hair";
  // The strands' layout: offsets, and colours / thickness when present (positions unused).
  std::shared_ptr<const StrandSetData> strands;
};

class AnimationFileWriter {
 public:
  virtual ~AnimationFileWriter() = default;
  // The next frame: the head pose and the strands in world coordinates (metres, y up) with the
  // layout's offsets. Throws std::invalid_argument for a wrong layout or non-finite points and
  // FileError for a failed write.
  virtual void write_frame(const anim::RigidPose& pose, const StrandSetData& strands) = 0;
  // After the last frame: completes the file and moves it into place. Until then nothing exists
  // at the path; a writer destroyed without finish() removes what it wrote.
  virtual ExportSummary finish() = 0;
};

// Opens a writer for `path` by its extension (.glb or .usda), with the scene's other exported
// nodes (options) written at rest. Throws FileError for another extension or an unwritable
// destination.
std::unique_ptr<AnimationFileWriter> open_animation_file(const std::filesystem::path& path,
                                                         const Scene& scene,
                                                         const SceneExportOptions& options,
                                                         const AnimationFileLayout& layout);

// The layout of a baked animation held in memory (its first strand frame gives the offsets and
// colours), for writing it through an AnimationFileWriter.
AnimationFileLayout animation_layout(const BakedAnimation& animation);

// True when open_animation_file can write the extension of `path`.
bool is_animation_file(const std::filesystem::path& path);

}  // namespace ss
