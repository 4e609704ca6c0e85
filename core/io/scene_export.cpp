#include "core/io/scene_export.hpp"

#include "core/io/file_error.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/gltf_export.hpp"
#include "core/io/strand_file.hpp"
#include "core/io/text_words.hpp"
#include "core/io/usd_export.hpp"

#include <stdexcept>

namespace ss {

bool is_scene_export_file(const std::filesystem::path& path) {
  const FileFormat* f = find_file_format(path);
  return f && f->writes_scene;
}

ExportSummary export_scene(const std::filesystem::path& path, const Scene& scene,
                           const SceneExportOptions& options, const BakedAnimation* animation) {
  const std::string ext = lower_extension(path);
  try {
    if (ext == ".gltf" || ext == ".glb") return write_gltf(path, scene, options, animation);
    if (ext == ".usda") return write_usda(path, scene, options, animation);
  } catch (const std::invalid_argument& e) {
    throw FileError(path, e.what());
  }
  throw FileError(path, "cannot write a scene as " + quote_token(ext) + " (" +
                            extension_list([](const FileFormat& f) { return f.writes_scene; }) +
                            ")");
}

StrandSetData strands_in_file_axes(const StrandSetData& strands, const ExportPreset& preset) {
  const Eigen::Matrix3f m = studio_to_file(preset).block<3, 3>(0, 0).cast<float>();
  StrandSetData out = strands;
  out.positions = strands.positions * m.transpose();
  if (out.root_normals.rows() > 0)
    out.root_normals = (strands.root_normals * m.transpose()).rowwise().normalized();
  if (out.thickness.size() > 0)
    out.thickness = strands.thickness / static_cast<float>(preset.metres_per_unit);
  return out;
}

namespace {

// The .hair info field for strands in a preset's axes: the studio's own marker only for its own
// axes, so a reader does not take other axes for metres and y up.
std::string hair_info_for(const ExportPreset& preset) {
  if (preset.name == export_presets().front().name) return kStrandStudioHairInfo;
  return "Strand Studio strands for " + preset.description;
}

}  // namespace

ExportSummary export_strands(const std::filesystem::path& path, const StrandSetData& strands,
                             const std::string& name, const ExportPreset& preset) {
  if (is_scene_export_file(path)) {
    Scene scene;
    scene.add(name, std::make_shared<const StrandSetData>(strands));
    SceneExportOptions options;
    options.preset = preset;
    return export_scene(path, scene, options);
  }
  write_strands(path, strands_in_file_axes(strands, preset), hair_info_for(preset));
  ExportSummary summary;
  summary.strand_sets = 1;
  summary.segments = strands.segment_count();
  return summary;
}

}  // namespace ss
