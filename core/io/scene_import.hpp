#pragma once
// Bringing a file into the scene: what it holds (inspect_import, for the import dialog and the
// CLI) and the payload converted to the studio's metres and y up (load_import). Formats are the
// rows of file_formats(); .ply, .obj, .gltf and .glb may hold a mesh or strands and are told
// apart by their content. See docs/import.md.
#include "core/geom/surface_query.hpp"
#include "core/io/unit_guess.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/scene/guide_set.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ss {

enum class ImportKind { Mesh, Strands, Guides };
const char* import_kind_name(ImportKind kind);  // "mesh", "strands", "guides"

// What a file holds, as read (before any conversion), and the conversion that would be guessed.
struct ImportPreview {
  std::filesystem::path path;
  std::string format;                       // the file_formats() row's name
  ImportKind detected = ImportKind::Mesh;   // Mesh (faces) or Strands (lines, polylines, points)
  std::size_t vertices = 0, triangles = 0;  // a mesh
  std::size_t strands = 0, points = 0;      // strands
  std::vector<std::string> labels;          // region labels a mesh carries, "Scalp: 1234 vertices"
  ImportGuess guess;                        // scale and up axis with their reasons
  double diagonal_m = 0;                    // bounding-box diagonal after the guessed conversion

  // "mesh, 1200 vertices, 2396 triangles" or "strands, 100 strands, 10000 points".
  std::string counts() const;
};

// How to load a file; unset fields are detected or guessed as inspect_import does.
struct ImportOptions {
  std::optional<ImportKind> as;
  std::optional<float> scale;  // file units to metres, finite and positive
  std::optional<char> up;      // the file's up axis: 'y' or 'z' (z is rotated to y up)
  // Guides: the meshes the roots may bind to (world transforms, tags = node ids); the one most
  // roots lie on within bind_tolerance metres is chosen.
  std::vector<geom::SurfaceMesh> bind_to;
  float bind_tolerance = 0.005f;
};

// What load_import made: exactly one payload, in metres, y up.
struct ImportResult {
  ImportKind kind = ImportKind::Mesh;
  std::string name;  // the file name without its extension, for the scene node
  std::shared_ptr<const MeshData> mesh;
  std::shared_ptr<const StrandSetData> strands;
  std::shared_ptr<const GuideSetData> guides;
  std::size_t unbound_roots = 0;  // guides whose root is farther than the tolerance from the mesh
  ImportGuess guess;              // the scale and up axis applied, and what was guessed
  std::string summary;            // one line for the message log: counts, units, up, binding
};

// True when some reader knows the extension of `path` (file_formats()).
bool is_importable_file(const std::filesystem::path& path);

// Reads the file and reports what it holds and the guessed conversion. Units: bounding-box
// diagonal > 300 means millimetres, > 3 centimetres, else metres (meshes and strands alike).
// Up axis: strands as guess_strand_import; meshes y for glTF (its convention), otherwise z when
// the box is tallest along z by more than 10% (heads and busts are taller than deep or wide),
// else y. Throws FileError naming the file and the problem.
ImportPreview inspect_import(const std::filesystem::path& path);

// Reads the file as options.as (default: detected) and converts it: positions x scale, z-up data
// rotated (x, y, z) -> (x, z, -y). Guides are bound to the nearest of options.bind_to. Throws
// FileError naming the file for unknown extensions, read errors, a mesh without faces, invalid
// options, a result whose bounding box is under 1 mm or over 100 m across (wrong units), or
// guides with no mesh to bind to; JobCancelled when `progress` (may be null) asks to cancel.
ImportResult load_import(const std::filesystem::path& path, const ImportOptions& options,
                         JobProgress* progress = nullptr);

}  // namespace ss
