#pragma once
// Strand Studio project files (.ssproj): the whole scene in one container file, a binary
// header, the bulk arrays as checksummed blobs, a JSON manifest describing every node, and a
// trailer that makes truncation detectable. The layout is documented in docs/project-format.md.
//
// Saving is atomic (see atomic_file.hpp): a crash or kill during a save leaves the previous file.
// Loading validates everything before touching the destination scene.
#include "core/scene/scene.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>

namespace ss {

// Current version of the container format written by save_project.
inline constexpr std::uint32_t kProjectFormatVersion = 1;
inline constexpr const char* kProjectExtension = ".ssproj";

struct ProjectSaveOptions {
  // Called from the saving thread after each chunk (at most 1 MiB) and once at the end with
  // bytes_written == total. May throw to abort the save; the previous file is then kept.
  std::function<void(std::size_t bytes_written, std::size_t total)> on_progress;
};

// Writes every node of `scene` (in scene order) to `path`, atomically. Throws FileError, and
// writes nothing, when the scene holds data a load would reject (sizes that disagree, non-finite
// positions, face indices out of range...) or the file cannot be written.
void save_project(const Scene& scene, const std::filesystem::path& path,
                  const ProjectSaveOptions& options = {});
// The same, also storing a free-form JSON "studio" section (workspace, view camera...).
void save_project(const Scene& scene, const std::filesystem::path& path,
                  const nlohmann::json& studio_state, const ProjectSaveOptions& options = {});

// Reads a project into `out`, replacing its nodes. Node ids are kept as saved and the scene's
// next id is raised past them, so references such as GuideSetData::mesh stay valid. Returns the
// studio section (an empty object when the file has none). On any error (missing, truncated or
// corrupt file, failed checksum, inconsistent data) throws FileError naming the file and the
// problem, and leaves `out` unchanged.
nlohmann::json load_project(const std::filesystem::path& path, Scene& out);

// CRC-32 (IEEE 802.3, the polynomial of zlib and PNG) of `bytes`, continuing from `crc`
// (pass the previous result to checksum data in pieces; 0 to start).
std::uint32_t crc32(std::span<const std::uint8_t> bytes, std::uint32_t crc = 0);

}  // namespace ss
