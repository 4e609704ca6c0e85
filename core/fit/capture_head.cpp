#include "core/fit/capture_head.hpp"

#include "core/capture/visual_hull.hpp"
#include "core/fit/scalp_labels.hpp"
#include "core/geom/laplacian_deform.hpp"
#include "core/geom/point_kd_tree.hpp"
#include "core/geom/similarity_icp.hpp"
#include "core/geom/surface_query.hpp"
#include "core/synthetic/head_mesh.hpp"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace ss::fit {

namespace {

using PointList = std::vector<Eigen::Vector3f>;

constexpr float kSlab = 0.10f;          // metres below the top taken as the cranium
constexpr float kSkinBand = 0.25f;      // metres below the top where skin tells the face
constexpr float kDeformReach = 0.015f;  // metres: farther hull points do not pull the template
constexpr double kDeformStiffness = 2.0;
constexpr float kCrownDrops[] = {0.0f, 0.03f, 0.06f, 0.1f};  // metres, coarse starts below the top
constexpr float kKeepWeight = 0.05f;  // pull of vertices without a hull target to where they are

Eigen::Vector3f to_eigen(const TriMesh::Point& p) {
  return {p[0], p[1], p[2]};
}

// The capture's visual hull as the head should meet it: `all` its surface points away from the
// grid's border, `targets` those the head's surface lies on (all of them when the body masks
// leave hair out; the skin when they cover the whole person, whose hull is the hair's there).
struct HullTargets {
  PointList all, targets, target_normals, skin;
  float top = 0;
  float cell = 0;
};

std::vector<SilhouetteView> silhouettes(const std::vector<FitViewInput>& views, BodyMaskKind kind) {
  std::vector<SilhouetteView> out;
  for (const FitViewInput& v : views) {
    if (v.body_mask.empty()) continue;
    SilhouetteView s{v.camera, v.body_mask};
    if (kind == BodyMaskKind::Person)
      for (std::size_t p = 0; p < s.mask.size() && p < v.hair_mask.size(); ++p)
        s.mask[p] = std::max(s.mask[p], v.hair_mask[p]);
    out.push_back(std::move(s));
  }
  return out;
}

// True when some view sees hull point p (unoccluded by the hull) on the body and not the hair.
bool seen_as_skin(const std::vector<FitViewInput>& views, const geom::SurfaceQuery& hull,
                  const Eigen::Vector3f& p, const Eigen::Vector3f& normal, float tolerance) {
  for (const FitViewInput& v : views) {
    if (v.body_mask.empty()) continue;
    const Eigen::Vector3f centre = v.camera.center().cast<float>();
    const Eigen::Vector3f ray = p - centre;
    const float distance = ray.norm();
    if (normal.dot(-ray) <= 0) continue;
    const Eigen::Vector2d uv = v.camera.project(p.cast<double>());
    if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() < v.camera.width && uv.y() < v.camera.height))
      continue;
    const std::size_t pix =
        static_cast<std::size_t>(uv.y()) * v.camera.width + static_cast<std::size_t>(uv.x());
    if (v.hair_mask[pix] > 127 || v.body_mask[pix] <= 127) continue;
    const geom::SurfaceHit hit = hull.pick(centre, ray / distance);
    if (!hit.valid() || hit.distance >= distance - tolerance) return true;
  }
  return false;
}

HullTargets hull_targets(const std::vector<FitViewInput>& views, BodyMaskKind kind,
                         int resolution) {
  std::vector<Camera> cameras;
  for (const FitViewInput& v : views) cameras.push_back(v.camera);
  VisualHullOptions options;
  options.resolution = resolution;
  // Half the views: regions fewer views see are the cones a sparse rig cannot carve (with 8
  // views they rise 14 cm above the head), and the subject fills every picture anyway.
  options.min_views = std::max<int>(2, static_cast<int>(cameras.size()) / 2);
  const VisualHull hull =
      carve_visual_hull(silhouettes(views, kind), camera_look_box(cameras), options);
  HullTargets t;
  t.cell = hull.field.spacing;
  const Eigen::Vector3f lo = hull.field.origin.array() + 2.5f * t.cell;
  const Eigen::Vector3f hi = hull.field.box_max().array() - 2.5f * t.cell;
  const TriMesh& mesh = hull.surface.mesh;
  PointList normals;
  for (const auto v : mesh.vertices()) {
    const Eigen::Vector3f p = to_eigen(mesh.point(v));
    if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    t.all.push_back(p);
    normals.push_back(to_eigen(mesh.normal(v)));
  }
  if (t.all.size() < 100)
    throw std::invalid_argument(
        "the visual hull of the body masks is too small to hold a head (nearly empty masks?)");
  auto shared = std::make_shared<MeshData>(hull.surface);
  const geom::SurfaceQuery query({geom::SurfaceMesh{shared}});
  std::vector<std::uint8_t> skin(t.all.size(), 0);
  tbb::parallel_for(std::size_t(0), t.all.size(), [&](std::size_t i) {
    skin[i] = seen_as_skin(views, query, t.all[i], normals[i], 2 * t.cell);
  });
  t.top = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < t.all.size(); ++i) {
    t.top = std::max(t.top, t.all[i].y());
    if (skin[i]) t.skin.push_back(t.all[i]);
    if (kind == BodyMaskKind::Head || skin[i]) {
      t.targets.push_back(t.all[i]);
      t.target_normals.push_back(normals[i]);
    }
  }
  if (t.targets.size() < 100)
    throw std::invalid_argument(
        "no view shows enough skin (body mask outside the hair mask) to place the head");
  return t;
}

PointList vertices_of(const MeshData& mesh) {
  PointList out;
  for (const auto v : mesh.mesh.vertices()) out.push_back(to_eigen(mesh.mesh.point(v)));
  return out;
}

// Points on the mesh's surface about `spacing` apart or closer: the vertices and, on larger
// triangles, a barycentric grid, so that coarse meshes align as well as dense ones.
PointList surface_samples(const MeshData& mesh, float spacing) {
  PointList out = vertices_of(mesh);
  for (const auto f : mesh.mesh.faces()) {
    Eigen::Vector3f c[3];
    int k = 0;
    for (const auto v : mesh.mesh.fv_range(f)) c[k++] = to_eigen(mesh.mesh.point(v));
    const float longest =
        std::max({(c[1] - c[0]).norm(), (c[2] - c[1]).norm(), (c[0] - c[2]).norm()});
    const int n = std::min(64, static_cast<int>(longest / spacing));
    for (int i = 1; i < n; ++i)
      for (int j = 1; i + j < n; ++j) {
        const float a = static_cast<float>(i) / n, b = static_cast<float>(j) / n;
        out.push_back(c[0] + a * (c[1] - c[0]) + b * (c[2] - c[0]));
      }
  }
  return out;
}

// Highest point and the horizontal centroid of the points within kSlab of it.
struct Crown {
  float top = 0;
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();  // x, z
};

Crown crown_of(const PointList& points) {
  Crown c;
  c.top = -std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& p : points) c.top = std::max(c.top, p.y());
  int count = 0;
  for (const Eigen::Vector3f& p : points)
    if (p.y() > c.top - kSlab) c.centre += Eigen::Vector2f(p.x(), p.z()), ++count;
  c.centre /= static_cast<float>(std::max(count, 1));
  return c;
}

// Directions (yaw about +y, radians) the face may look: towards the skin the views see near
// the top, else the four quarters.
std::vector<double> yaw_candidates(const HullTargets& hull, const Crown& crown) {
  Eigen::Vector2f sum = Eigen::Vector2f::Zero();
  int count = 0;
  for (const Eigen::Vector3f& p : hull.skin)
    if (p.y() > hull.top - kSkinBand) sum += Eigen::Vector2f(p.x(), p.z()), ++count;
  if (count > 50) {
    const Eigen::Vector2f d = sum / static_cast<float>(count) - crown.centre;
    if (d.norm() > 0.01f) return {std::atan2(d.x(), d.y())};
  }
  const double q = std::numbers::pi / 2;
  return {0, q, 2 * q, 3 * q};
}

// Source (face towards +z) to capture: turned by `yaw` about +y, its crown on the hull's.
Eigen::Affine3d coarse_pose(const Crown& source, const Crown& target, double yaw) {
  const Eigen::Vector3d from(source.centre.x(), source.top, source.centre.y());
  const Eigen::Vector3d to(target.centre.x(), target.top, target.centre.y());
  return Eigen::Translation3d(to) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) *
         Eigen::Translation3d(-from);
}

struct Alignment {
  Eigen::Affine3d source_to_capture = Eigen::Affine3d::Identity();
  double rms = std::numeric_limits<double>::infinity();
  int pairs = 0;
  double scale = 1;
};

// The similarity that puts `source` on the hull: ICP of the hull's targets onto the source's
// surface (every target has a partner on the head, not every head point one on a partial
// hull), from the pose as given (when `in_place`) and from the coarse poses; the best wins.
Alignment align_to_hull(const MeshData& source, const HullTargets& hull, bool in_place) {
  const PointList samples = surface_samples(source, 0.6f * hull.cell);
  const Crown source_crown = crown_of(samples), hull_crown = crown_of(hull.all);
  std::vector<Eigen::Affine3d> starts;
  if (in_place) starts.push_back(Eigen::Affine3d::Identity());
  // A hull carved by few views rises above the crown: the crowns are also matched lower.
  for (double yaw : yaw_candidates(hull, hull_crown))
    for (float drop : kCrownDrops) {
      Crown lowered = hull_crown;
      lowered.top -= drop;
      starts.push_back(coarse_pose(source_crown, lowered, yaw));
    }
  geom::SimilarityIcpOptions rigid;
  rigid.max_distance = 0.05f;
  rigid.scale = false;
  geom::SimilarityIcpOptions similar = rigid;
  similar.scale = true;
  Alignment best;
  for (const Eigen::Affine3d& start : starts) {
    // Rigid first: far from the answer, pairs are poor and a free scale shrinks to fit them.
    const geom::SimilarityIcpResult near =
        geom::similarity_icp(hull.targets, samples, start.inverse(), rigid);
    const geom::SimilarityIcpResult r =
        geom::similarity_icp(hull.targets, samples, near.transform, similar);
    if (r.pairs < similar.min_pairs || !(r.rms < best.rms)) continue;
    best = {r.transform.inverse(), r.rms, r.pairs, 1.0 / r.scale};
  }
  return best;
}

MeshData transformed(const MeshData& mesh, const Eigen::Affine3d& pose) {
  MeshData out = mesh;
  const Eigen::Affine3f f = pose.cast<float>();
  for (const auto v : out.mesh.vertices()) {
    const Eigen::Vector3f p = f * to_eigen(out.mesh.point(v));
    out.mesh.set_point(v, {p.x(), p.y(), p.z()});
  }
  out.update_normals();
  return out;
}

// Pulls the vertices of `head` onto the hull points near them that face the same way, twice,
// keeping the surface's detail (Laplacian deformation).
void deform_onto_hull(MeshData& head, const HullTargets& hull) {
  geom::PointVectorAdaptor adaptor{&hull.targets};
  geom::PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  // The nearest hull target within kDeformReach, or -1.
  const auto nearest_target = [&](const Eigen::Vector3f& p) {
    std::uint32_t index = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> result(1);
    result.init(&index, &d2);
    tree.findNeighbors(result, p.data(), nanoflann::SearchParams());
    return d2 <= kDeformReach * kDeformReach ? static_cast<int>(index) : -1;
  };
  for (int round = 0; round < 2; ++round) {
    std::vector<geom::DeformTarget> targets;
    for (const auto v : head.mesh.vertices()) {
      const Eigen::Vector3f p = to_eigen(head.mesh.point(v));
      const int hit = nearest_target(p);
      if (hit >= 0 && to_eigen(head.mesh.normal(v)).dot(hull.target_normals[hit]) >= 0.5f)
        targets.push_back({v.idx(), hull.targets[hit], 1.0f});
      else  // held softly where it is: no free drift of the parts the hull says nothing about
        targets.push_back({v.idx(), p, kKeepWeight});
    }
    const PointList moved = geom::laplacian_deform(head.mesh, targets, kDeformStiffness);
    for (const auto v : head.mesh.vertices()) {
      const Eigen::Vector3f& p = moved[static_cast<std::size_t>(v.idx())];
      head.mesh.set_point(v, {p.x(), p.y(), p.z()});
    }
    head.update_normals();
  }
}

// Each vertex of `to` takes the label of the nearest vertex of `from`.
void transfer_labels(MeshData& to, const MeshData& from) {
  PointList points;
  for (const auto v : from.mesh.vertices()) points.push_back(to_eigen(from.mesh.point(v)));
  geom::PointVectorAdaptor adaptor{&points};
  geom::PointKdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  to.labels.assign(to.mesh.n_vertices(), 0);
  for (const auto v : to.mesh.vertices()) {
    const Eigen::Vector3f p = to_eigen(to.mesh.point(v));
    std::uint32_t index = 0;
    float d2 = 0;
    nanoflann::KNNResultSet<float, std::uint32_t> result(1);
    result.init(&index, &d2);
    tree.findNeighbors(result, p.data(), nanoflann::SearchParams());
    to.labels[static_cast<std::size_t>(v.idx())] = from.labels[index];
  }
}

void check_mesh(const MeshData& mesh, const std::string& name) {
  if (mesh.mesh.n_faces() == 0) throw std::invalid_argument(name + " has no faces");
  for (const auto v : mesh.mesh.vertices())
    if (!to_eigen(mesh.mesh.point(v)).allFinite())
      throw std::invalid_argument(name + " has non-finite vertices");
}

std::string millimetres(double metres) {
  std::ostringstream s;
  s.precision(3);
  s << metres * 1000 << " mm";
  return s.str();
}

void check_alignment(const Alignment& a, const std::string& name, double max_residual) {
  if (a.pairs == 0)
    throw std::invalid_argument(name +
                                " could not be aligned to the capture's visual hull "
                                "(no point of the hull came within 5 cm of it)");
  if (a.scale < 1.0 / 3 || a.scale > 3)
    throw std::invalid_argument(name + " would have to be scaled by " +
                                std::to_string(a.scale).substr(0, 5) +
                                " to fit the capture: is it in other units than the capture?");
  if (a.rms > max_residual)
    throw std::invalid_argument(name +
                                " could not be aligned to the capture's visual hull: rms "
                                "residual " +
                                millimetres(a.rms) + " (at most " + millimetres(max_residual) +
                                " accepted)");
}

// The template bust, labelled as the template is, aligned onto `target`.
MeshData aligned_template(const HullTargets& target, const CaptureHeadOptions& options,
                          CaptureHead* out) {
  synthetic::HeadParams params;
  params.variation = 0;
  const MeshData bust = synthetic::make_head_bust(params);
  const Alignment a = align_to_hull(bust, target, false);
  check_alignment(a, "the template bust", options.max_residual);
  out->residual = a.rms;
  out->scale = a.scale;
  return transformed(bust, a.source_to_capture);
}

// The given mesh aligned to the hull, with the labels of the template aligned onto it (onto
// the mesh itself, a better target than the hull it was aligned to).
MeshData aligned_mesh(const HullTargets& hull, const CaptureHeadOptions& options,
                      CaptureHead* out) {
  check_mesh(*options.mesh, options.mesh_name);
  const Alignment a = align_to_hull(*options.mesh, hull, true);
  check_alignment(a, options.mesh_name, options.max_residual);
  MeshData head = transformed(*options.mesh, a.source_to_capture);
  HullTargets surface;
  surface.all = surface_samples(head, 0.6f * hull.cell);
  surface.targets = surface.all;
  surface.skin = hull.skin;
  surface.top = crown_of(surface.all).top;
  surface.cell = hull.cell;
  CaptureHead ignored;
  transfer_labels(head, aligned_template(surface, options, &ignored));
  out->residual = a.rms;
  out->scale = a.scale;
  return head;
}

}  // namespace

const char* body_mask_kind_name(BodyMaskKind kind) {
  switch (kind) {
    case BodyMaskKind::Head:
      return "head and body under the hair";
    case BodyMaskKind::Person:
      return "the whole person, hair included";
    case BodyMaskKind::None:
      break;
  }
  return "none";
}

BodyMaskKind classify_body_masks(const std::vector<FitViewInput>& views) {
  std::size_t hair = 0, both = 0;
  bool any = false;
  for (const FitViewInput& v : views) {
    if (v.body_mask.empty() || v.body_mask.size() != v.hair_mask.size()) continue;
    any = true;
    for (std::size_t p = 0; p < v.hair_mask.size(); ++p)
      if (v.hair_mask[p] > 127) ++hair, both += v.body_mask[p] > 127;
  }
  if (!any) return BodyMaskKind::None;
  return both >= 0.97 * static_cast<double>(hair) ? BodyMaskKind::Person : BodyMaskKind::Head;
}

CaptureHead head_for_capture(const std::vector<FitViewInput>& views,
                             const CaptureHeadOptions& options) {
  CaptureHead out;
  out.masks = classify_body_masks(views);
  if (out.masks == BodyMaskKind::None)
    throw std::invalid_argument(
        "the capture has no body masks (masks/body/), so the head cannot be told from the hair; "
        "give a head mesh with scalp labels");
  set_job_status(options.progress, "visual hull");
  const HullTargets hull = hull_targets(views, out.masks, options.hull_resolution);
  throw_if_cancelled(options.progress);
  set_job_fraction(options.progress, 0.4);
  set_job_status(options.progress, "aligning the head");
  MeshData head =
      options.mesh ? aligned_mesh(hull, options, &out) : aligned_template(hull, options, &out);
  throw_if_cancelled(options.progress);
  // Masks of the whole person show the skull only where it is skin: the face, whose hull
  // points are too few and too near the hair to reshape the template by (measured: the
  // deformation made the head farther from the truth there), so the template keeps its shape.
  if (!options.mesh && out.masks == BodyMaskKind::Head) deform_onto_hull(head, hull);
  set_job_fraction(options.progress, 0.8);
  set_job_status(options.progress, "labelling the scalp");
  const ScalpLabelStats stats = label_scalp_from_views(head, views);
  out.scalp_vertices = stats.scalp;
  out.head = std::make_shared<MeshData>(std::move(head));
  out.method = (options.mesh ? options.mesh_name + " aligned to the visual hull"
                             : std::string("template bust fitted to the visual hull")) +
               " (rms " + millimetres(out.residual) + ", scale " +
               std::to_string(out.scale).substr(0, 5) + "), scalp from the hair masks (" +
               std::to_string(stats.scalp) + " vertices, " + std::to_string(stats.seen) + " of " +
               std::to_string(stats.head_vertices) + " head vertices seen)";
  out.notes.push_back(std::string("body masks: ") + body_mask_kind_name(out.masks));
  if (out.scale < 0.7 || out.scale > 1.4)
    out.notes.push_back("the head came out " + std::to_string(out.scale).substr(0, 4) +
                        " times the template's size: are the capture's units right?");
  set_job_fraction(options.progress, 1.0);
  return out;
}

}  // namespace ss::fit
