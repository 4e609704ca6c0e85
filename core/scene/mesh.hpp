#pragma once
// Mesh payload: an OpenMesh triangle mesh with vertex/face normals and optional per-vertex labels.
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ss {

struct TriMeshTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3f Point;
  typedef OpenMesh::Vec3f Normal;
  VertexAttributes(OpenMesh::Attributes::Normal);
  FaceAttributes(OpenMesh::Attributes::Normal);
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<TriMeshTraits>;

// Region labels stored per vertex. Values are stable: they are written to project files.
enum class RegionLabel : std::uint8_t { Unlabelled = 0, Scalp = 1, Hair = 2, Body = 3, Face = 4 };
const char* region_label_name(RegionLabel label);

struct MeshData {
  TriMesh mesh;                      // positions in metres, normals kept up to date
  std::vector<std::uint8_t> labels;  // empty, or one RegionLabel value per vertex
  std::string source_path;           // file the mesh came from, empty when generated
  // Drawn in this colour (linear RGB in [0, 1]) instead of the default grey, e.g. to tell the
  // views of a scan apart; hair stays marked when label colours are on. Unset by default.
  std::optional<std::array<float, 3>> display_color;

  bool has_labels() const { return labels.size() == mesh.n_vertices() && !labels.empty(); }
  // Recomputes face and vertex normals (area-weighted face normals averaged per vertex).
  void update_normals();
  // Number of vertices carrying the given label.
  std::size_t count_label(RegionLabel label) const;
  // One label per face (empty without labels): the label two or three of its vertices carry,
  // else Unlabelled, so the faces fall into a partition of regions. The exporters' rule for
  // region subsets (USD) and primitives (glTF).
  std::vector<std::uint8_t> face_labels() const;
};

// The display colour of a region (linear RGB in [0, 1]), as resources/shaders/mesh.frag draws
// it with label colours on; exported as the region's material colour.
std::array<float, 3> region_label_color(RegionLabel label);

// While one is alive, OpenMesh's own diagnostics (omerr, omlog) are off. Code that builds a mesh
// and reports a rejected face itself holds one, so that OpenMesh's "PolyMeshT::add_face: complex
// edge" does not reach stderr before the studio's own message. Nests; safe from several threads.
class QuietOpenMesh {
 public:
  QuietOpenMesh();
  ~QuietOpenMesh();
  QuietOpenMesh(const QuietOpenMesh&) = delete;
  QuietOpenMesh& operator=(const QuietOpenMesh&) = delete;
};

}  // namespace ss
