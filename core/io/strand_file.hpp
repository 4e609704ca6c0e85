#pragma once
// One entry point for strand files: the format follows the extension (.hair, .data, .bin, .ply,
// .obj, any case; .gltf and .glb line primitives are read only); see docs/strand-formats.md. The
// formats are the rows of file_formats() (core/io/file_formats.hpp).
#include "core/io/unit_guess.hpp"
#include "core/scene/strand_set.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace ss {

struct StrandImportOptions {
  std::optional<float> scale;  // file units to metres; guessed when absent
  std::optional<char> up;      // 'y' or 'z': the file's up axis; guessed when absent
};

// How read_strands interprets a file: the scale and up axis it applied and a one-line account
// of what it guessed (empty when nothing was guessed).
using StrandImportGuess = ImportGuess;

// Decides scale and up axis for strands read from a file of format `extension` (".hair", ...)
// holding `raw` in file units and axes. Units: the bounding-box diagonal > 300 means
// millimetres (0.001), > 3 centimetres (0.01), else metres. Up axis: y for .gltf and .glb (the
// glTF convention), z for .hair, otherwise z
// when the mean root-to-tip direction points mostly along -z (its -z part exceeds the x and y
// parts), else y. A .hair whose info field starts with kStrandStudioHairInfo was written by
// write_strands and is read as metres, y up. Given options are used as they are.
StrandImportGuess guess_strand_import(const StrandSetData& raw, const std::string& extension,
                                      const StrandImportOptions& options,
                                      const std::string& hair_info = {});

// Reads strands and converts them to metres and y up: positions and thickness are multiplied by
// the scale, and z-up data is rotated (x, y, z) -> (x, z, -y). When `note` is given it receives
// the guess's one-line note. Throws FileError naming the file for unknown extensions, read
// errors, invalid options (scale not finite and positive, up not 'y' or 'z') and results that
// fail StrandSetData::validate().
StrandSetData read_strands(const std::filesystem::path& path, const StrandImportOptions& options,
                           std::string* note = nullptr);
// read_strands, handing back the whole guess (scale, up axis and their notes).
StrandSetData read_strands(const std::filesystem::path& path, const StrandImportOptions& options,
                           StrandImportGuess* guess);

// Writes strands (metres, y up, no conversion) in the format of the extension, atomically: .hair
// with segment, point and optional thickness/colour arrays and kStrandStudioHairInfo in its info
// field (or `hair_info`, for strands moved into another tool's axes); .data; .bin (extra floats
// 0); .ply dialect (c), binary; .obj polylines. Throws FileError naming the file for unknown
// extensions, data the format cannot hold, or I/O errors.
void write_strands(const std::filesystem::path& path, const StrandSetData& strands);
void write_strands(const std::filesystem::path& path, const StrandSetData& strands,
                   const std::string& hair_info);

// True when the extension of `path` names a strand format read_strands knows (.gltf and .glb
// too, though such a file may hold only a mesh: read_strands then says so).
bool is_strand_file(const std::filesystem::path& path);
// True when write_strands can write the extension of `path` (not .gltf / .glb: see write_gltf).
bool is_strand_write_file(const std::filesystem::path& path);

inline constexpr const char* kStrandStudioHairInfo = "Strand Studio strands: metres, y up";

// (x, y, z) -> (x, z, -y): z-up data to y-up, in place (positions and root normals).
void rotate_z_up_to_y_up(StrandSetData& strands);

}  // namespace ss
