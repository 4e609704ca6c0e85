#pragma once
// The prims of the USD writer (usd_export.cpp): curves, meshes with region subsets, camera rigs.
// Internal to core/io. Positions are turned into the preset's file coordinates here; every
// function writes whole prims (or whole attributes) through a usda::Writer.
#include "core/io/export_options.hpp"
#include "core/io/usda_text.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

#include <limits>
#include <string>
#include <vector>

namespace ss::usd {

// Strands without thickness: 40 µm radius at the root (human hair is 50-100 µm across) narrowing
// linearly to 20 % of it at the tip. Widths are diameters.
inline constexpr float kDefaultRootRadius = 40e-6f;
inline constexpr float kDefaultTipFraction = 0.2f;

// Studio world (metres, y up) to the preset's file coordinates: file = to_file * studio, a
// rotation of the axes and a uniform scale.
struct FileSpace {
  explicit FileSpace(const ExportPreset& preset);
  Eigen::Matrix4d to_file, from_file;
  Eigen::Matrix3d linear;  // the upper 3x3 of to_file
  Eigen::Matrix3d axes;    // its rotation
  double scale = 1;        // file units per metre

  // A transform between studio coordinates expressed between file coordinates; a prim with it
  // over points given in file coordinates lands where the studio shows them.
  Eigen::Matrix4d conjugate(const Eigen::Matrix4d& m) const { return to_file * m * from_file; }
  Eigen::Vector3f point(const Eigen::Vector3f& p) const {
    return (linear * p.cast<double>()).cast<float>();
  }
};

// Axis-aligned box, file coordinates.
struct Extent {
  Eigen::Vector3f min = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity());
  Eigen::Vector3f max = -min;
  void add(const Eigen::Vector3f& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool empty() const { return !(min.x() <= max.x()); }
};

// The curves of a set that USD linear curves can hold (two points or more).
struct CurveSelection {
  std::vector<std::uint32_t> strands;  // indices into the set, in order
  std::size_t points = 0;              // points of those curves
  std::size_t skipped = 0;             // curves with fewer than two points
};
CurveSelection select_curves(const std::vector<std::uint32_t>& offsets);

// `def Type "name" (customData = { string name = "studio name" }) {`; no metadata block for an
// empty studio name. Leaves the writer inside the prim's braces.
void open_prim(usda::Writer& w, const std::string& type, const std::string& name,
               const std::string& studio_name, const std::string& api_schema = {});
// xformOp:transform and xformOpOrder; nothing for the identity.
void write_transform(usda::Writer& w, const Eigen::Matrix4d& m);

// A BasisCurves prim of a strand or guide set.
struct CurvesPrim {
  std::string name, studio_name;
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // file coordinates
  const StrandSetData* layout = nullptr;                    // offsets, colours and thickness
  CurveSelection curves;
  bool guide = false;
  const PointMatrix* curve_colors = nullptr;  // one colour per strand of the set, or null
};
// Opens the prim and writes everything but points and extent (type, counts, widths, primvars,
// transform); the caller writes the points, then close_curves.
void open_curves(usda::Writer& w, const CurvesPrim& c, const FileSpace& space);
// The value of `points` (an array of the selected curves' points of `positions`, in file
// coordinates); grows `extent` by each point.
void write_points_value(usda::Writer& w, const std::vector<std::uint32_t>& offsets,
                        const PointMatrix& positions, const CurveSelection& sel,
                        const FileSpace& space, Extent& extent);
// Largest half width of the curves, file units: how far the tube reaches beyond the points.
float max_half_width(const CurvesPrim& c, const FileSpace& space);
// `(min, max)` padded by `pad`, the value of a float3[] extent.
void write_extent_value(usda::Writer& w, const Extent& e, float pad);

// A Mesh prim with normals, displayColor and the region labels as GeomSubsets.
void write_mesh(usda::Writer& w, const std::string& name, const std::string& studio_name,
                const Eigen::Matrix4d& transform, const MeshData& mesh, const FileSpace& space,
                ExportSummary& summary);

// Cameras of a rig that USD can describe (image size and focal lengths positive).
std::size_t usable_cameras(const CameraRigData& rig);
// An Xform of the rig with one Camera prim per usable camera.
void write_camera_rig(usda::Writer& w, const std::string& name, const std::string& studio_name,
                      const Eigen::Matrix4d& transform, const CameraRigData& rig,
                      const FileSpace& space, ExportSummary& summary);

}  // namespace ss::usd
