#pragma once
// The one table of file formats the studio reads and writes, by extension: the import dialog's
// filter, the CLI help, is_mesh_file and is_strand_file all come from it, so a format is added
// in one place.
#include <filesystem>
#include <string>
#include <vector>

namespace ss {

struct FileFormat {
  const char* extension;               // lower case, with the dot: ".ply"
  const char* name;                    // what the file is, for help text and the dialog
  bool reads_mesh, writes_mesh;        // read_mesh_file / write_mesh_file
  bool reads_strands, writes_strands;  // read_strands / write_strands
  bool writes_scene;                   // export_scene: a whole scene in one file
};

// Every format, in the order help text lists them.
const std::vector<FileFormat>& file_formats();

// The format of `path`'s extension (any case), or nullptr when no row has it.
const FileFormat* find_file_format(const std::filesystem::path& path);

// The extension of `path` in lower case, with the dot ("" when it has none).
std::string lower_extension(const std::filesystem::path& path);

// "ext, ext and ext" of the rows that `pick` accepts, for messages ("unknown extension (...)").
template <class Pick>
std::string extension_list(Pick pick) {
  std::vector<std::string> names;
  for (const FileFormat& f : file_formats())
    if (pick(f)) names.push_back(f.extension);
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return out;
}

}  // namespace ss
