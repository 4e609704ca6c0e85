#include "core/io/usd_prims.hpp"

#include <array>
#include <cmath>

namespace ss::usd {

namespace {

using usda::Writer;

constexpr std::size_t kTuplesPerLine = 8, kScalarsPerLine = 16;
// The viewport's uniform strand colour, for sets without colours.
const Eigen::Vector3f kDefaultColour(0.42f, 0.27f, 0.16f);
// Cameras: a full-frame sensor width; clipping planes as the glTF writer's (metres).
constexpr double kSensorWidthMm = 36.0;
constexpr double kNearMetres = 0.01, kFarMetres = 100.0;

// Ends an attribute line whose value was just written with an interpolation metadata block.
void end_with_interpolation(Writer& w, const char* interpolation) {
  w.text(" (");
  w.end();
  w.indent();
  w.line(std::string("interpolation = \"") + interpolation + "\"");
  w.outdent();
  w.line(")");
}

template <class F>
void scalar_array(Writer& w, std::size_t n, F&& at) {
  w.text("[");
  for (std::size_t i = 0; i < n; ++i) {
    w.separator(i, kScalarsPerLine);
    w.number(at(i));
  }
  w.text("]");
}

template <class F>
void tuple_array(Writer& w, std::size_t n, F&& at) {
  w.text("[");
  for (std::size_t i = 0; i < n; ++i) {
    w.separator(i, kTuplesPerLine);
    w.tuple(at(i));
  }
  w.text("]");
}

// Calls f(point row, index along the curve, curve size) for the points of the selected curves.
template <class F>
void for_each_point(const std::vector<std::uint32_t>& offsets, const CurveSelection& sel, F&& f) {
  for (std::uint32_t s : sel.strands) {
    const std::uint32_t n = offsets[s + 1] - offsets[s];
    for (std::uint32_t k = 0; k < n; ++k) f(offsets[s] + k, k, n);
  }
}

// Points the offsets describe: a layout's positions may be left empty.
Eigen::Index layout_points(const StrandSetData& s) {
  return s.offsets.empty() ? 0 : static_cast<Eigen::Index>(s.offsets.back());
}

// Radius of a point, metres: the set's thickness, or the default taper.
float radius(const StrandSetData& s, std::uint32_t row, std::uint32_t k, std::uint32_t n) {
  if (s.thickness.size() == layout_points(s) && s.thickness.size() > 0) return s.thickness[row];
  const float t = static_cast<float>(k) / static_cast<float>(n - 1);
  return kDefaultRootRadius * (1.f - (1.f - kDefaultTipFraction) * t);
}

void write_widths(Writer& w, const CurvesPrim& c, const FileSpace& space) {
  const double scale = 2 * space.scale;
  std::size_t i = 0;
  w.start();
  w.text("float[] widths = [");
  for_each_point(c.layout->offsets, c.curves,
                 [&](std::uint32_t row, std::uint32_t k, std::uint32_t n) {
                   w.separator(i++, kScalarsPerLine);
                   w.number(static_cast<float>(scale * radius(*c.layout, row, k, n)));
                 });
  w.text("]");
  end_with_interpolation(w, "vertex");
}

void write_curve_colours(Writer& w, const CurvesPrim& c) {
  const StrandSetData& s = *c.layout;
  w.start();
  w.text("color3f[] primvars:displayColor = ");
  if (s.colors.rows() == layout_points(s) && s.colors.rows() > 0) {
    std::size_t i = 0;
    w.text("[");
    for_each_point(s.offsets, c.curves, [&](std::uint32_t row, std::uint32_t, std::uint32_t) {
      w.separator(i++, kTuplesPerLine);
      w.tuple(s.colors.row(row).transpose());
    });
    w.text("]");
    end_with_interpolation(w, "vertex");
  } else if (c.curve_colors) {
    tuple_array(w, c.curves.strands.size(), [&](std::size_t i) -> Eigen::Vector3f {
      return c.curve_colors->row(c.curves.strands[i]).transpose();
    });
    end_with_interpolation(w, "uniform");
  } else {
    w.text("[");
    w.tuple(kDefaultColour);
    w.text("]");
    end_with_interpolation(w, "constant");
  }
}

// groom_guide and groom_id, one value per curve as Unreal's groom schema has them.
void write_groom_primvars(Writer& w, const CurvesPrim& c) {
  const std::size_t n = c.curves.strands.size();
  w.start();
  w.text("int[] primvars:groom_guide = ");
  scalar_array(w, n, [&](std::size_t) { return std::int64_t{c.guide ? 1 : 0}; });
  end_with_interpolation(w, "uniform");
  w.start();
  w.text("int[] primvars:groom_id = ");
  scalar_array(w, n, [&](std::size_t i) { return std::int64_t{c.curves.strands[i]}; });
  end_with_interpolation(w, "uniform");
}

Eigen::Vector3f face_vertex_normal(const TriMesh& m, TriMesh::VertexHandle v,
                                   const FileSpace& space) {
  Eigen::Vector3d n(m.normal(v)[0], m.normal(v)[1], m.normal(v)[2]);
  n = space.axes * n;
  const double len = n.norm();
  if (!(len > 0) || !std::isfinite(len))
    return (space.axes * Eigen::Vector3d::UnitY()).cast<float>();
  return (n / len).cast<float>();
}

void write_mesh_topology(Writer& w, const TriMesh& m) {
  w.start();
  w.text("int[] faceVertexCounts = ");
  scalar_array(w, m.n_faces(), [](std::size_t) { return std::int64_t{3}; });
  w.end();
  std::vector<std::int64_t> index;
  index.reserve(m.n_faces() * 3);
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) index.push_back(v.idx());
  w.start();
  w.text("int[] faceVertexIndices = ");
  scalar_array(w, index.size(), [&](std::size_t i) { return index[i]; });
  w.end();
}

Extent write_mesh_points(Writer& w, const TriMesh& m, const FileSpace& space) {
  Extent extent;
  w.start();
  w.text("point3f[] points = ");
  tuple_array(w, m.n_vertices(), [&](std::size_t i) {
    const auto p = m.point(TriMesh::VertexHandle(static_cast<int>(i)));
    const Eigen::Vector3f q = space.point(Eigen::Vector3f(p[0], p[1], p[2]));
    extent.add(q);
    return q;
  });
  w.end();
  return extent;
}

std::string region_subset_name(std::uint8_t value) {
  if (value <= static_cast<std::uint8_t>(RegionLabel::Face))
    return region_label_name(static_cast<RegionLabel>(value));
  return "label_" + std::to_string(value);
}

void write_region_subsets(Writer& w, const MeshData& mesh) {
  const std::vector<std::uint8_t> region = mesh.face_labels();
  std::array<std::vector<std::int64_t>, 256> faces;
  for (std::size_t f = 0; f < region.size(); ++f)
    faces[region[f]].push_back(static_cast<std::int64_t>(f));
  // Every face is in exactly one subset.
  w.line("uniform token subsetFamily:region:familyType = \"partition\"");
  for (std::size_t value = 0; value < faces.size(); ++value) {
    if (faces[value].empty()) continue;
    const std::string name = region_subset_name(static_cast<std::uint8_t>(value));
    open_prim(w, "GeomSubset", name, {});
    w.line("uniform token elementType = \"face\"");
    w.line("uniform token familyName = \"region\"");
    w.start();
    w.text("int[] indices = ");
    scalar_array(w, faces[value].size(), [&](std::size_t i) { return faces[value][i]; });
    w.end();
    w.close();
  }
}

// Camera to rig, COLMAP's camera (x right, y down, z forward) turned 180° about x into USD's
// (y up, looking down -z).
Eigen::Matrix4d camera_to_rig(const Camera& c) {
  Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  pose.topLeftCorner<3, 3>() = c.rotation.normalized().toRotationMatrix().transpose() *
                               Eigen::Vector3d(1, -1, -1).asDiagonal();
  pose.topRightCorner<3, 1>() = c.center();
  return pose;
}

void float_attribute(Writer& w, const char* name, double value) {
  w.start();
  w.text("float ");
  w.text(name);
  w.text(" = ");
  w.number(static_cast<float>(value));
  w.end();
}

// Focal length and aperture in millimetres of a 36 mm wide sensor; the offsets place the
// principal point: the aperture's centre is the image centre, measured from the optical axis
// (x right, y up).
void write_lens(Writer& w, const Camera& c, const FileSpace& space) {
  const double mm_per_pixel_x = kSensorWidthMm / c.width;
  const double focal = c.fx * mm_per_pixel_x;
  const double vertical = focal * c.height / c.fy;
  float_attribute(w, "focalLength", focal);
  float_attribute(w, "horizontalAperture", kSensorWidthMm);
  float_attribute(w, "verticalAperture", vertical);
  float_attribute(w, "horizontalApertureOffset", (0.5 * c.width - c.cx) * mm_per_pixel_x);
  float_attribute(w, "verticalApertureOffset", (c.cy - 0.5 * c.height) * vertical / c.height);
  w.start();
  w.text("float2 clippingRange = (");
  w.number(static_cast<float>(kNearMetres * space.scale));
  w.text(", ");
  w.number(static_cast<float>(kFarMetres * space.scale));
  w.text(")");
  w.end();
  w.line("token projection = \"perspective\"");
}

bool usable(const Camera& c) {
  return c.width > 0 && c.height > 0 && c.fx > 0 && c.fy > 0 && std::isfinite(c.fx) &&
         std::isfinite(c.fy) && std::isfinite(c.cx) && std::isfinite(c.cy);
}

}  // namespace

FileSpace::FileSpace(const ExportPreset& preset)
    : to_file(studio_to_file(preset)),
      from_file(to_file.inverse()),
      linear(to_file.topLeftCorner<3, 3>()),
      scale(1.0 / preset.metres_per_unit) {
  axes = linear / scale;
}

CurveSelection select_curves(const std::vector<std::uint32_t>& offsets) {
  CurveSelection sel;
  for (std::size_t s = 0; s + 1 < offsets.size(); ++s) {
    const std::uint32_t n = offsets[s + 1] - offsets[s];
    if (n >= 2) {
      sel.strands.push_back(static_cast<std::uint32_t>(s));
      sel.points += n;
    } else {
      ++sel.skipped;
    }
  }
  return sel;
}

void open_prim(Writer& w, const std::string& type, const std::string& name,
               const std::string& studio_name, const std::string& api_schema) {
  if (studio_name.empty() && api_schema.empty()) {
    w.open("def " + type + " " + usda::quoted(name));
    return;
  }
  w.line("def " + type + " " + usda::quoted(name) + " (");
  w.indent();
  if (!api_schema.empty()) w.line("prepend apiSchemas = [" + usda::quoted(api_schema) + "]");
  if (!studio_name.empty()) {
    w.line("customData = {");
    w.indent();
    w.line("string name = " + usda::quoted(studio_name));
    w.outdent();
    w.line("}");
  }
  w.outdent();
  w.open(")");
}

void write_transform(Writer& w, const Eigen::Matrix4d& m) {
  if (m.isIdentity(1e-12)) return;
  w.start();
  w.text("matrix4d xformOp:transform = ");
  w.matrix(m);
  w.end();
  w.line("uniform token[] xformOpOrder = [\"xformOp:transform\"]");
}

void open_curves(Writer& w, const CurvesPrim& c, const FileSpace& space) {
  // Unreal's USD importer takes prims with its GroomAPI schema for grooms; other tools ignore it.
  open_prim(w, "BasisCurves", c.name, c.studio_name, "GroomAPI");
  w.line("uniform token type = \"linear\"");
  w.line("uniform token wrap = \"nonperiodic\"");
  w.start();
  w.text("int[] curveVertexCounts = ");
  const auto& offsets = c.layout->offsets;
  scalar_array(w, c.curves.strands.size(), [&](std::size_t i) {
    const std::uint32_t s = c.curves.strands[i];
    return std::int64_t{offsets[s + 1] - offsets[s]};
  });
  w.end();
  write_widths(w, c, space);
  write_curve_colours(w, c);
  write_groom_primvars(w, c);
  write_transform(w, c.transform);
}

void write_points_value(Writer& w, const std::vector<std::uint32_t>& offsets,
                        const PointMatrix& positions, const CurveSelection& sel,
                        const FileSpace& space, Extent& extent) {
  std::size_t i = 0;
  w.text("[");
  for_each_point(offsets, sel, [&](std::uint32_t row, std::uint32_t, std::uint32_t) {
    w.separator(i++, kTuplesPerLine);
    const Eigen::Vector3f p = space.point(positions.row(row).transpose());
    extent.add(p);
    w.tuple(p);
  });
  w.text("]");
}

float max_half_width(const CurvesPrim& c, const FileSpace& space) {
  float r = 0;
  for_each_point(c.layout->offsets, c.curves,
                 [&](std::uint32_t row, std::uint32_t k, std::uint32_t n) {
                   r = std::max(r, radius(*c.layout, row, k, n));
                 });
  return static_cast<float>(r * space.scale);
}

void write_extent_value(Writer& w, const Extent& e, float pad) {
  w.text("[");
  w.tuple(e.min.array() - pad);
  w.text(", ");
  w.tuple(e.max.array() + pad);
  w.text("]");
}

void write_mesh(Writer& w, const std::string& name, const std::string& studio_name,
                const Eigen::Matrix4d& transform, const MeshData& mesh, const FileSpace& space,
                ExportSummary& summary) {
  const TriMesh& m = mesh.mesh;
  open_prim(w, "Mesh", name, studio_name);
  w.line("uniform token orientation = \"rightHanded\"");
  w.line("uniform token subdivisionScheme = \"none\"");
  write_mesh_topology(w, m);
  const Extent extent = write_mesh_points(w, m, space);
  if (m.has_vertex_normals()) {
    w.start();
    w.text("normal3f[] normals = ");
    tuple_array(w, m.n_vertices(), [&](std::size_t i) {
      return face_vertex_normal(m, TriMesh::VertexHandle(static_cast<int>(i)), space);
    });
    end_with_interpolation(w, "vertex");
  }
  w.start();
  w.text("float3[] extent = ");
  write_extent_value(w, extent, 0.f);
  w.end();
  if (mesh.display_color) {
    const auto& c = *mesh.display_color;
    w.start();
    w.text("color3f[] primvars:displayColor = [");
    w.tuple(Eigen::Vector3f(c[0], c[1], c[2]));
    w.text("]");
    end_with_interpolation(w, "constant");
  }
  write_transform(w, transform);
  if (mesh.has_labels()) write_region_subsets(w, mesh);
  w.close();
  ++summary.meshes;
  summary.triangles += m.n_faces();
}

std::size_t usable_cameras(const CameraRigData& rig) {
  std::size_t n = 0;
  for (const Camera& c : rig.cameras) n += usable(c);
  return n;
}

void write_camera_rig(Writer& w, const std::string& name, const std::string& studio_name,
                      const Eigen::Matrix4d& transform, const CameraRigData& rig,
                      const FileSpace& space, ExportSummary& summary) {
  open_prim(w, "Xform", name, studio_name);
  write_transform(w, transform);
  // The rig's transform is conjugated into file coordinates; a camera keeps its own axes and
  // file units, so its matrix is rigid: to_file * pose * (1 / scale).
  Eigen::Matrix4d unscale = Eigen::Matrix4d::Identity();
  unscale.topLeftCorner<3, 3>() /= space.scale;
  usda::PrimNames names;
  bool distortion = false;
  for (const Camera& c : rig.cameras) {
    if (!usable(c)) continue;
    open_prim(w, "Camera", names.unique(c.name), c.name);
    write_lens(w, c, space);
    write_transform(w, space.to_file * camera_to_rig(c) * unscale);
    w.close();
    ++summary.cameras;
    distortion = distortion || !c.distortion.empty();
  }
  w.close();
  if (distortion)
    summary.notes.push_back(studio_name +
                            ": USD cameras hold no lens distortion; the coefficients are left out");
  if (usable_cameras(rig) < rig.cameras.size())
    summary.notes.push_back(studio_name + ": " +
                            std::to_string(rig.cameras.size() - usable_cameras(rig)) +
                            " cameras without image size or focal length left out");
}

}  // namespace ss::usd
