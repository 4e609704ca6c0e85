#include "core/io/file_formats.hpp"

#include <algorithm>
#include <cctype>

namespace ss {

const std::vector<FileFormat>& file_formats() {
  // Columns: extension, name, reads mesh, writes mesh, reads strands, writes strands, writes a
  // whole scene (export_scene).
  static const std::vector<FileFormat> table = {
      {".ply", "PLY: meshes (label property) or strands (points, strand/edge elements)", true, true,
       true, true, false},
      {".obj", "Wavefront OBJ: faces (mesh) or l polylines (strands)", true, true, true, true,
       false},
      {".stl", "STL mesh, ASCII or binary", true, false, false, false, false},
      {".gltf", "glTF 2.0: TRIANGLES (mesh) or LINES / LINE_STRIP (strands)", true, false, true,
       false, true},
      {".glb", "binary glTF 2.0: TRIANGLES (mesh) or LINES / LINE_STRIP (strands)", true, false,
       true, false, true},
      {".usda", "USD text layer: meshes, basis curves, cameras, animation (written only)", false,
       false, false, false, true},
      {".hair", "Cem Yuksel .hair strands", false, false, true, true, false},
      {".data", "USC-HairSalon .data strands", false, false, true, true, false},
      {".bin", "CT2Hair .bin strands", false, false, true, true, false},
  };
  return table;
}

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

const FileFormat* find_file_format(const std::filesystem::path& path) {
  const std::string ext = lower_extension(path);
  for (const FileFormat& f : file_formats())
    if (ext == f.extension) return &f;
  return nullptr;
}

}  // namespace ss
