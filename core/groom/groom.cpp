#include "core/groom/groom.hpp"

#include "core/geom/surface_query.hpp"

#include <Eigen/Geometry>

#include <memory>
#include <stdexcept>
#include <string>

namespace ss::groom {

namespace {

using Vec3 = Eigen::Vector3f;

// Positions of the vertices carrying `label`, for the frame-field fit.
PointMatrix labelled_points(const MeshData& mesh, RegionLabel label) {
  std::size_t n = 0;
  const auto want = static_cast<std::uint8_t>(label);
  for (std::uint8_t l : mesh.labels) n += l == want;
  PointMatrix points(static_cast<Eigen::Index>(n), 3);
  Eigen::Index row = 0;
  for (const auto vh : mesh.mesh.vertices()) {
    if (mesh.labels[static_cast<std::size_t>(vh.idx())] != want) continue;
    const auto& q = mesh.mesh.point(vh);
    points.row(row++) = Eigen::RowVector3f(q[0], q[1], q[2]);
  }
  return points;
}

Vec3 face_normal(const MeshData& data, int face, const Vec3& weights) {
  const TriMesh& mesh = data.mesh;
  const TriMesh::FaceHandle fh(face);
  Vec3 p[3], n[3];
  int a = 0;
  for (const auto vh : mesh.fv_range(fh)) {
    if (a == 3) break;
    const auto& q = mesh.point(vh);
    p[a] = Vec3(q[0], q[1], q[2]);
    if (mesh.has_vertex_normals()) {
      const auto& m = mesh.normal(vh);
      n[a] = Vec3(m[0], m[1], m[2]);
    } else {
      n[a] = Vec3::Zero();
    }
    ++a;
  }
  Vec3 v = weights.x() * n[0] + weights.y() * n[1] + weights.z() * n[2];
  if (a == 3 && v.allFinite() && v.norm() > 1e-6f) return v.normalized();
  const Vec3 c = a == 3 ? Vec3((p[1] - p[0]).cross(p[2] - p[0])) : Vec3::Zero();
  return c.norm() > 0 ? Vec3(c.normalized()) : Vec3(0, 1, 0);
}

}  // namespace

PointMatrix guide_root_normals(const GuideSetData& guides, const MeshData& mesh) {
  const StrandSetData& curves = guides.curves;
  const std::size_t G = curves.strand_count();
  const auto rows = static_cast<Eigen::Index>(G);
  if (curves.root_normals.rows() == rows && G > 0 && curves.root_normals.allFinite()) {
    PointMatrix out = curves.root_normals;
    bool ok = true;
    for (Eigen::Index g = 0; g < rows && ok; ++g) {
      const float len = out.row(g).norm();
      ok = len > 1e-6f;
      if (ok) out.row(g) /= len;
    }
    if (ok) return out;
  }
  PointMatrix out(rows, 3);
  std::unique_ptr<geom::SurfaceQuery> query;
  const int faces = static_cast<int>(mesh.mesh.n_faces());
  for (std::size_t g = 0; g < G; ++g) {
    if (curves.strand_size(g) == 0)
      throw std::invalid_argument("guide_root_normals: guide " + std::to_string(g) + " is empty");
    const bool bound = g < guides.root_faces.size() && guides.root_faces[g] >= 0 &&
                       guides.root_faces[g] < faces &&
                       guides.root_barycentric.rows() == static_cast<Eigen::Index>(G) &&
                       guides.root_barycentric.row(static_cast<Eigen::Index>(g)).allFinite();
    if (bound) {
      out.row(static_cast<Eigen::Index>(g)) =
          face_normal(mesh, guides.root_faces[g],
                      guides.root_barycentric.row(static_cast<Eigen::Index>(g)).transpose())
              .transpose();
      continue;
    }
    if (!query) {
      if (faces == 0)
        throw std::invalid_argument("guide_root_normals: guide " + std::to_string(g) +
                                    " is unbound and the mesh has no faces");
      query = std::make_unique<geom::SurfaceQuery>(std::vector<geom::SurfaceMesh>{
          {std::shared_ptr<const MeshData>(std::shared_ptr<const MeshData>(), &mesh)}});
    }
    const geom::SurfaceHit hit = query->closest_point(curves.root(g));
    if (!hit.valid())
      throw std::invalid_argument("guide_root_normals: no face found for guide " +
                                  std::to_string(g));
    out.row(static_cast<Eigen::Index>(g)) =
        face_normal(mesh, hit.face, hit.barycentric).transpose();
  }
  return out;
}

void FibreGenerator::reset() {
  mesh_.reset();
  root_key_.reset();
  roots_ = {};
  field_ = {};
  binding_ = {};
  have_binding_ = false;
  reuse_ = {};
}

StrandSetData FibreGenerator::generate(const std::shared_ptr<const MeshData>& mesh,
                                       const GuideSetData& guides,
                                       const GroomDescription& description,
                                       const geom::HairVolume* volume) {
  if (!mesh) throw std::invalid_argument("FibreGenerator: no scalp mesh");
  if (guides.curves.strand_count() == 0) throw std::invalid_argument("FibreGenerator: no guides");
  reuse_ = {};
  const RootKey key{mesh.get(),
                    description.scalp_label,
                    description.fibre_count,
                    description.root_seed,
                    description.face_direction,
                    description.up};
  if (root_key_ && *root_key_ == key) {
    reuse_.roots = true;
  } else {
    root_key_.reset();
    have_binding_ = false;
    ScalpSamplingOptions sampling;
    sampling.label = description.scalp_label;
    sampling.seed = description.root_seed;
    roots_ = sample_scalp(*mesh, description.fibre_count, sampling);
    field_ = fit_scalp_frame_field(labelled_points(*mesh, description.scalp_label),
                                   description.face_direction, description.up);
    mesh_ = mesh;
    root_key_ = key;
  }
  const PointMatrix normals = guide_root_normals(guides, *mesh);
  const GuideShapes shapes =
      prepare_guides(guides.curves, normals, field_, description.fibres.points);
  if (have_binding_ && binding_.matches(shapes.roots, description.binding)) {
    reuse_.binding = true;
  } else {
    have_binding_ = false;
    binding_ = bind_fibres(roots_, shapes.roots, field_, description.binding);
    have_binding_ = true;
  }
  return interpolate_fibres(roots_, binding_, shapes, description.fibres, volume);
}

StrandSetData generate_fibres(const MeshData& mesh, const GuideSetData& guides,
                              const GroomDescription& description, const geom::HairVolume* volume) {
  FibreGenerator generator;
  return generator.generate(
      std::shared_ptr<const MeshData>(std::shared_ptr<const MeshData>(), &mesh), guides,
      description, volume);
}

StrandSetData generate_fibres(const Scene& scene, const GroomDescription& description,
                              const geom::HairVolume* volume) {
  const Node* guide_node = scene.find(description.guides);
  if (!guide_node || guide_node->kind != NodeKind::GuideSet || !guide_node->as<GuideSetData>())
    throw std::invalid_argument("generate_fibres: node " + std::to_string(description.guides) +
                                " is not a guide set");
  const auto guides = guide_node->as<GuideSetData>();
  const NodeId mesh_id = description.mesh ? description.mesh : guides->mesh;
  const Node* mesh_node = scene.find(mesh_id);
  if (!mesh_node || mesh_node->kind != NodeKind::Mesh || !mesh_node->as<MeshData>())
    throw std::invalid_argument("generate_fibres: node " + std::to_string(mesh_id) +
                                " is not a mesh");
  FibreGenerator generator;
  return generator.generate(mesh_node->as<MeshData>(), *guides, description, volume);
}

}  // namespace ss::groom
