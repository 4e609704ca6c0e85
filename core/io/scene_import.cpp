#include "core/io/scene_import.hpp"

#include "core/groom/guide_binding.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/gltf_import.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/ply_reader.hpp"
#include "core/io/strand_file.hpp"
#include "core/io/text_words.hpp"

#include <algorithm>
#include <cmath>
#include <string_view>

namespace ss {

namespace {

namespace fs = std::filesystem;

constexpr double kSmallestDiagonal = 0.001;  // metres: smaller is a unit mistake
constexpr double kLargestDiagonal = 100.0;

bool obj_has_faces(const std::vector<std::uint8_t>& bytes) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  for (std::size_t pos = 0; pos < text.size();) {
    const TextLine l = text_line(text, pos);
    const std::string_view line = text.substr(pos, l.end - pos);
    if (line.size() > 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) return true;
    if (line.size() > 2 && line[0] == 'l' && (line[1] == ' ' || line[1] == '\t')) return false;
    pos = l.next;
  }
  return true;  // neither faces nor lines: read as a mesh, which then says it has no faces
}

bool ply_has_faces(const std::vector<std::uint8_t>& bytes, const fs::path& path) {
  for (const PlyElement& e : read_ply_header(bytes, path).elements)
    if (e.name == "face" && e.count > 0) return true;
  return false;
}

// Mesh or Strands, from the extension or, for formats holding either, the content.
ImportKind detect_kind(const fs::path& path) {
  const FileFormat* format = find_file_format(path);
  if (!format)
    throw FileError(path, "cannot import " + quote_token(lower_extension(path)) + " files (" +
                              extension_list([](const FileFormat&) { return true; }) + ")");
  if (!format->reads_strands) return ImportKind::Mesh;
  if (!format->reads_mesh) return ImportKind::Strands;
  const std::string ext = format->extension;
  if (ext == ".gltf" || ext == ".glb")
    return read_gltf_geometry(path).triangles.triangles.empty() ? ImportKind::Strands
                                                                : ImportKind::Mesh;
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  const bool faces = ext == ".obj" ? obj_has_faces(bytes) : ply_has_faces(bytes, path);
  return faces ? ImportKind::Mesh : ImportKind::Strands;
}

Eigen::AlignedBox3d mesh_box(const MeshData& m) {
  Eigen::AlignedBox3d box;
  for (const auto v : m.mesh.vertices()) {
    const auto& p = m.mesh.point(v);
    box.extend(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  return box;
}

ImportGuess guess_mesh_import(const MeshData& raw, const fs::path& path,
                              const ImportOptions& options) {
  ImportGuess g;
  const Eigen::AlignedBox3d box = mesh_box(raw);
  const Eigen::Vector3d size =
      box.isEmpty() ? Eigen::Vector3d::Zero() : Eigen::Vector3d(box.sizes());
  if (options.scale)
    g.scale = *options.scale;
  else
    guess_units_from_diagonal(size.norm(), g);
  const std::string ext = lower_extension(path);
  const std::string box_text = " (bounding box " + guess_number(size.x()) + " x " +
                               guess_number(size.y()) + " x " + guess_number(size.z());
  if (options.up) {
    g.up = *options.up;
  } else if (ext == ".gltf" || ext == ".glb") {
    g.up_note = "up axis: y (the glTF convention)";
  } else if (size.z() > 1.1 * size.y() && size.z() > 1.1 * size.x()) {
    g.up = 'z';
    g.up_note = "up axis: z" + box_text + " is tallest along z), rotated to y up";
  } else {
    g.up_note = "up axis: y" + box_text + " is not tallest along z)";
  }
  finish_guess_note(g);
  return g;
}

void convert_mesh(MeshData& m, const ImportGuess& g) {
  for (const auto v : m.mesh.vertices()) {
    auto p = m.mesh.point(v) * g.scale;
    if (g.up == 'z') p = TriMesh::Point(p[0], p[2], -p[1]);
    m.mesh.set_point(v, p);
  }
  m.update_normals();
}

MeshData read_raw_mesh(const fs::path& path) {
  MeshData raw = read_mesh_file(path);
  if (raw.mesh.n_faces() == 0)
    throw FileError(path, "the mesh has no faces (" + std::to_string(raw.mesh.n_vertices()) +
                              " vertices and no triangles); import it as strands if the points "
                              "are strands");
  return raw;
}

std::vector<std::string> label_counts(const MeshData& m) {
  std::vector<std::string> out;
  if (!m.has_labels()) return out;
  for (int l = 0; l < 256; ++l) {
    const std::size_t n = m.count_label(static_cast<RegionLabel>(l));
    if (n > 0)
      out.push_back(std::string(region_label_name(static_cast<RegionLabel>(l))) + ": " +
                    std::to_string(n) + " vertices");
  }
  return out;
}

void check_options(const fs::path& path, const ImportOptions& o) {
  if (o.scale && !(std::isfinite(*o.scale) && *o.scale > 0))
    throw FileError(path, "the scale must be a positive finite number");
  if (o.up && *o.up != 'y' && *o.up != 'z') throw FileError(path, "the up axis must be 'y' or 'z'");
}

// Refuses sizes no head or hairstyle has: the units were wrong.
void check_size(const fs::path& path, double diagonal, const ImportGuess& g) {
  if (diagonal >= kSmallestDiagonal && diagonal <= kLargestDiagonal) return;
  throw FileError(path, "scaled by " + guess_number(g.scale) + ", the bounding box is " +
                            guess_number(diagonal) +
                            " m across (outside 1 mm .. 100 m): wrong units? choose the units "
                            "or scale by hand");
}

double strands_diagonal(const StrandSetData& s) {
  if (s.point_count() == 0) return 0;
  return (s.positions.colwise().maxCoeff() - s.positions.colwise().minCoeff())
      .cast<double>()
      .norm();
}

StrandImportOptions strand_options(const ImportOptions& o) {
  return {o.scale, o.up};
}

std::string guide_note(std::size_t guides, std::size_t unbound, const std::string& mesh) {
  if (unbound == 0) return "all " + std::to_string(guides) + " roots bound to " + mesh;
  return std::to_string(guides - unbound) + " of " + std::to_string(guides) + " roots bound to " +
         mesh + ", " + std::to_string(unbound) + " farther than the tolerance stay unbound";
}

void load_mesh(const fs::path& path, const ImportOptions& options, ImportResult& r,
               JobProgress* progress) {
  MeshData mesh = read_raw_mesh(path);
  throw_if_cancelled(progress);
  set_job_fraction(progress, 0.7);
  r.guess = guess_mesh_import(mesh, path, options);
  convert_mesh(mesh, r.guess);
  check_size(path, mesh_box(mesh).sizes().norm(), r.guess);
  r.summary = std::to_string(mesh.mesh.n_vertices()) + " vertices, " +
              std::to_string(mesh.mesh.n_faces()) + " triangles";
  r.mesh = std::make_shared<const MeshData>(std::move(mesh));
}

void bind_loaded_guides(const fs::path& path, const ImportOptions& options, StrandSetData curves,
                        ImportResult& r) {
  if (options.bind_to.empty())
    throw FileError(path, "importing as guides needs a mesh in the scene to bind the roots to");
  groom::GuideBinding b = groom::bind_guides(curves, options.bind_to, options.bind_tolerance);
  r.unbound_roots = b.unbound;
  const std::string mesh = b.mesh < 0 ? "no mesh" : "mesh " + std::to_string(b.guides.mesh);
  r.summary += "; " + guide_note(curves.strand_count(), b.unbound, mesh);
  r.guides = std::make_shared<const GuideSetData>(std::move(b.guides));
}

void load_strands(const fs::path& path, const ImportOptions& options, ImportResult& r,
                  JobProgress* progress) {
  StrandSetData s = read_strands(path, strand_options(options), &r.guess);
  set_job_fraction(progress, 0.7);
  check_size(path, strands_diagonal(s), r.guess);
  r.summary =
      std::to_string(s.strand_count()) + " strands, " + std::to_string(s.point_count()) + " points";
  throw_if_cancelled(progress);
  if (r.kind == ImportKind::Guides) {
    set_job_status(progress, "binding roots");
    bind_loaded_guides(path, options, std::move(s), r);
  } else {
    r.strands = std::make_shared<const StrandSetData>(std::move(s));
  }
}

}  // namespace

const char* import_kind_name(ImportKind kind) {
  switch (kind) {
    case ImportKind::Mesh:
      return "mesh";
    case ImportKind::Strands:
      return "strands";
    case ImportKind::Guides:
      return "guides";
  }
  return "?";
}

std::string ImportPreview::counts() const {
  if (detected == ImportKind::Mesh)
    return "mesh, " + std::to_string(vertices) + " vertices, " + std::to_string(triangles) +
           " triangles";
  return "strands, " + std::to_string(strands) + " strands, " + std::to_string(points) + " points";
}

bool is_importable_file(const fs::path& path) {
  return find_file_format(path) != nullptr;
}

ImportPreview inspect_import(const fs::path& path) {
  ImportPreview p;
  p.path = path;
  p.detected = detect_kind(path);
  p.format = find_file_format(path)->name;
  if (p.detected == ImportKind::Mesh) {
    const MeshData raw = read_raw_mesh(path);
    p.vertices = raw.mesh.n_vertices();
    p.triangles = raw.mesh.n_faces();
    p.labels = label_counts(raw);
    p.guess = guess_mesh_import(raw, path, {});
    p.diagonal_m = mesh_box(raw).sizes().norm() * p.guess.scale;
  } else {
    const StrandSetData s = read_strands(path, StrandImportOptions{}, &p.guess);
    p.strands = s.strand_count();
    p.points = s.point_count();
    p.diagonal_m = strands_diagonal(s);
  }
  return p;
}

ImportResult load_import(const fs::path& path, const ImportOptions& options,
                         JobProgress* progress) {
  check_options(path, options);
  set_job_status(progress, "reading " + path.filename().string());
  ImportResult r;
  r.kind = options.as ? *options.as : detect_kind(path);
  r.name = path.stem().string();
  throw_if_cancelled(progress);
  set_job_fraction(progress, 0.1);
  if (r.kind == ImportKind::Mesh)
    load_mesh(path, options, r, progress);
  else
    load_strands(path, options, r, progress);
  throw_if_cancelled(progress);
  set_job_fraction(progress, 1.0);
  r.summary = std::string(import_kind_name(r.kind)) + " " + r.name + ": " + r.summary +
              (r.guess.note.empty() ? "" : "; " + r.guess.note);
  return r;
}

}  // namespace ss
