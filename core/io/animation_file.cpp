#include "core/io/animation_file.hpp"

#include "core/io/file_error.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/glb_animation_stream.hpp"
#include "core/io/text_words.hpp"
#include "core/io/usd_export.hpp"

namespace ss {

std::unique_ptr<AnimationFileWriter> open_animation_file(const std::filesystem::path& path,
                                                         const Scene& scene,
                                                         const SceneExportOptions& options,
                                                         const AnimationFileLayout& layout) {
  const std::string ext = lower_extension(path);
  if (ext == ".glb") return open_glb_animation(path, scene, options, layout);
  if (ext == ".usda") return open_usda_animation(path, scene, options, layout);
  throw FileError(path,
                  "a whole animation is written to a .glb or .usda file, not " + quote_token(ext));
}

AnimationFileLayout animation_layout(const BakedAnimation& a) {
  AnimationFileLayout layout;
  layout.frames = a.rotations.size();
  layout.frames_per_second = a.frames_per_second;
  layout.rigid_nodes = a.rigid_nodes;
  layout.replaces = a.replaces;
  layout.strands_name = a.strands_name;
  if (!a.strand_frames.empty()) layout.strands = a.strand_frames.front();
  return layout;
}

bool is_animation_file(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  return ext == ".glb" || ext == ".usda";
}

}  // namespace ss
