#include "core/groom/guide_edit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

namespace ss::groom {

RegionSurface::RegionSurface(std::shared_ptr<const MeshData> mesh, RegionLabel label)
    : mesh_(std::move(mesh)), label_(label) {
  if (!mesh_ || !mesh_->has_labels()) return;
  const TriMesh& m = mesh_->mesh;
  auto region = std::make_shared<MeshData>();
  std::vector<TriMesh::VertexHandle> remap(m.n_vertices());
  for (auto f : m.faces()) {
    bool inside = true;
    for (auto v : m.fv_range(f))
      inside = inside && mesh_->labels[static_cast<std::size_t>(v.idx())] ==
                             static_cast<std::uint8_t>(label_);
    if (!inside) continue;
    std::vector<TriMesh::VertexHandle> corners;
    for (auto v : m.fv_range(f)) {
      auto& r = remap[static_cast<std::size_t>(v.idx())];
      if (!r.is_valid()) r = region->mesh.add_vertex(m.point(v));
      corners.push_back(r);
    }
    region->mesh.add_face(corners);
    faces_.push_back(f.idx());
  }
  if (faces_.empty()) return;
  query_.set_meshes({geom::SurfaceMesh{region, Eigen::Matrix4f::Identity(), 0}});
}

std::optional<GuideRoot> RegionSurface::snap(const Eigen::Vector3f& p) const {
  if (faces_.empty()) return std::nullopt;
  const geom::SurfaceHit hit = query_.closest_point(p);
  if (!hit.valid()) return std::nullopt;
  GuideRoot root;
  root.face = faces_[static_cast<std::size_t>(hit.face)];
  root.barycentric = hit.barycentric;
  root.position = hit.point;
  const TriMesh& m = mesh_->mesh;
  Eigen::Vector3f n = Eigen::Vector3f::Zero();
  int k = 0;
  for (auto v : m.fv_range(m.face_handle(root.face))) {
    const auto vn = m.has_vertex_normals() ? m.normal(v) : TriMesh::Normal(0, 0, 0);
    n += hit.barycentric[k++] * Eigen::Vector3f(vn[0], vn[1], vn[2]);
  }
  root.normal = n.norm() > 1e-12f ? Eigen::Vector3f(n.normalized()) : hit.normal;
  return root;
}

Polyline resample_polyline(const Polyline& curve, int points) {
  if (points < 1) throw std::invalid_argument("resample_polyline: points must be at least 1");
  if (curve.empty()) return {};
  std::vector<float> arc(curve.size(), 0.f);
  for (std::size_t i = 1; i < curve.size(); ++i)
    arc[i] = arc[i - 1] + (curve[i] - curve[i - 1]).norm();
  const float total = arc.back();
  if (!(total > 0.f) || points == 1) return Polyline(static_cast<std::size_t>(points), curve[0]);
  Polyline out;
  out.reserve(static_cast<std::size_t>(points));
  std::size_t seg = 0;
  for (int k = 0; k < points; ++k) {
    const float s = total * static_cast<float>(k) / static_cast<float>(points - 1);
    while (seg + 2 < curve.size() && arc[seg + 1] < s) ++seg;
    const float len = arc[seg + 1] - arc[seg];
    const float t = len > 0.f ? std::clamp((s - arc[seg]) / len, 0.f, 1.f) : 0.f;
    out.push_back(curve[seg] + t * (curve[seg + 1] - curve[seg]));
  }
  out.front() = curve.front();
  out.back() = curve.back();
  return out;
}

Polyline guide_from_stroke(const std::vector<geom::SurfaceHit>& stroke, float offset,
                           const GuideRoot& root, int points) {
  Polyline lifted{root.position};
  for (const geom::SurfaceHit& hit : stroke) {
    if (!hit.valid()) continue;
    const Eigen::Vector3f p = hit.point + offset * hit.normal;
    if ((p - lifted.back()).norm() > 1e-5f) lifted.push_back(p);
  }
  float length = 0.f;
  for (std::size_t i = 1; i < lifted.size(); ++i) length += (lifted[i] - lifted[i - 1]).norm();
  if (length < 1e-3f) return {};
  return resample_polyline(lifted, std::max(points, 2));
}

namespace {

std::vector<float> segment_lengths(const Polyline& c) {
  std::vector<float> l;
  for (std::size_t i = 1; i < c.size(); ++i) l.push_back((c[i] - c[i - 1]).norm());
  return l;
}

}  // namespace

Polyline smooth_polyline(const Polyline& curve, int passes, float strength) {
  if (curve.size() < 3) return curve;
  strength = std::clamp(strength, 0.f, 1.f);
  Polyline c = curve;
  for (int pass = 0; pass < passes; ++pass) {
    Polyline next = c;
    for (std::size_t i = 1; i + 1 < c.size(); ++i)
      next[i] = c[i] + strength * (0.5f * (c[i - 1] + c[i + 1]) - c[i]);
    const std::size_t t = c.size() - 1;
    next[t] = c[t] + strength * ((2.f * c[t - 1] - c[t - 2]) - c[t]) * 0.5f;
    c = std::move(next);
  }
  return c;
}

Polyline cut_polyline(const Polyline& curve, float fraction) {
  if (curve.size() < 2) return curve;
  fraction = std::clamp(fraction, 1e-3f, 1.f);
  const std::vector<float> lengths = segment_lengths(curve);
  float total = 0.f;
  for (float l : lengths) total += l;
  const float keep = total * fraction;
  Polyline part{curve[0]};
  float walked = 0.f;
  for (std::size_t i = 1; i < curve.size(); ++i) {
    if (walked + lengths[i - 1] >= keep) {
      const float t = lengths[i - 1] > 0.f ? (keep - walked) / lengths[i - 1] : 0.f;
      part.push_back(curve[i - 1] + t * (curve[i] - curve[i - 1]));
      break;
    }
    walked += lengths[i - 1];
    part.push_back(curve[i]);
  }
  return resample_polyline(part, static_cast<int>(curve.size()));
}

Polyline extend_polyline(const Polyline& curve, float length) {
  if (curve.size() < 2 || !(length > 0.f)) return curve;
  const Eigen::Vector3f d = curve.back() - curve[curve.size() - 2];
  if (d.norm() < 1e-12f) return curve;
  Polyline longer = curve;
  longer.push_back(curve.back() + d.normalized() * length);
  return resample_polyline(longer, static_cast<int>(curve.size()));
}

Polyline drag_point(const Polyline& curve, int index, const Eigen::Vector3f& target, float radius) {
  if (index < 0 || index >= static_cast<int>(curve.size())) return curve;
  const Eigen::Vector3f delta = target - curve[static_cast<std::size_t>(index)];
  radius = std::max(radius, 1.f);
  Polyline out = curve;
  for (int i = 0; i < static_cast<int>(curve.size()); ++i) {
    if (i == 0 && index != 0) continue;
    const float d = std::abs(static_cast<float>(i - index)) / radius;
    if (d >= 1.f) continue;
    // Smooth (cosine) falloff: full weight at the point, zero slope at the radius.
    const float w = 0.5f * (1.f + std::cos(std::numbers::pi_v<float> * d));
    out[static_cast<std::size_t>(i)] += w * delta;
  }
  return out;
}

void keep_above_surface(Polyline& curve, const geom::SurfaceQuery& surface, float offset) {
  for (std::size_t i = 1; i < curve.size(); ++i) {
    const float sd = surface.signed_distance(curve[i]);
    if (!std::isfinite(sd) || sd >= offset) continue;
    const geom::SurfaceHit hit = surface.closest_point(curve[i]);
    if (!hit.valid()) continue;
    // The closest point's normal faces outwards on closed meshes oriented counter-clockwise.
    curve[i] = hit.point + hit.normal * offset;
  }
}

Polyline guide_curve(const GuideSetData& guides, std::size_t index) {
  const StrandSetData& c = guides.curves;
  Polyline out;
  if (index >= c.strand_count()) return out;
  for (std::uint32_t i = c.offsets[index]; i < c.offsets[index + 1]; ++i)
    out.push_back(c.positions.row(i).transpose());
  return out;
}

Eigen::Vector3f guide_color(std::size_t index) {
  const float h = std::fmod(static_cast<float>(index) * 0.618034f, 1.f);
  Eigen::Vector3f c;
  const float offsets[3] = {0.f, 4.f, 2.f};
  for (int i = 0; i < 3; ++i)
    c[i] = std::clamp(std::abs(std::fmod(h * 6.f + offsets[i], 6.f) - 3.f) - 1.f, 0.f, 1.f);
  return 0.25f + 0.7f * c.array();
}

namespace {

// The guide set rebuilt from curves and per-guide data.
struct GuideRows {
  std::vector<Polyline> curves;
  std::vector<std::int32_t> faces;
  std::vector<Eigen::Vector3f> barycentric, colors, normals;
};

GuideRows rows_of(const GuideSetData& g) {
  GuideRows r;
  const std::size_t n = g.curves.strand_count();
  for (std::size_t i = 0; i < n; ++i) {
    r.curves.push_back(guide_curve(g, i));
    r.faces.push_back(i < g.root_faces.size() ? g.root_faces[i] : -1);
    r.barycentric.push_back(
        static_cast<Eigen::Index>(i) < g.root_barycentric.rows()
            ? Eigen::Vector3f(g.root_barycentric.row(static_cast<Eigen::Index>(i)).transpose())
            : Eigen::Vector3f::Zero());
    r.colors.push_back(
        static_cast<Eigen::Index>(i) < g.guide_colors.rows()
            ? Eigen::Vector3f(g.guide_colors.row(static_cast<Eigen::Index>(i)).transpose())
            : guide_color(i));
    r.normals.push_back(
        static_cast<Eigen::Index>(i) < g.curves.root_normals.rows()
            ? Eigen::Vector3f(g.curves.root_normals.row(static_cast<Eigen::Index>(i)).transpose())
            : Eigen::Vector3f::UnitY());
  }
  return r;
}

GuideSetData set_of(const GuideSetData& like, const GuideRows& r) {
  GuideSetData g;
  g.mesh = like.mesh;
  g.curves = StrandSetData::from_polylines(r.curves);
  const auto n = static_cast<Eigen::Index>(r.curves.size());
  g.curves.root_normals.resize(n, 3);
  g.root_barycentric.resize(n, 3);
  g.guide_colors.resize(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    g.curves.root_normals.row(i) = r.normals[static_cast<std::size_t>(i)].transpose();
    g.root_barycentric.row(i) = r.barycentric[static_cast<std::size_t>(i)].transpose();
    g.guide_colors.row(i) = r.colors[static_cast<std::size_t>(i)].transpose();
  }
  g.root_faces = r.faces;
  return g;
}

void set_root(GuideRows& r, std::size_t i, const GuideRoot& root) {
  r.faces[i] = root.face;
  r.barycentric[i] = root.barycentric;
  r.normals[i] = root.normal;
}

}  // namespace

GuideSetData with_guide_added(const GuideSetData& guides, const Polyline& curve,
                              const GuideRoot& root, const Eigen::Vector3f& color) {
  if (curve.empty()) throw std::invalid_argument("with_guide_added: empty curve");
  GuideRows r = rows_of(guides);
  r.curves.push_back(curve);
  r.faces.push_back(-1);
  r.barycentric.emplace_back();
  r.colors.push_back(color);
  r.normals.emplace_back();
  set_root(r, r.curves.size() - 1, root);
  return set_of(guides, r);
}

GuideSetData with_guide_replaced(const GuideSetData& guides, std::size_t index,
                                 const Polyline& curve, const std::optional<GuideRoot>& root) {
  GuideRows r = rows_of(guides);
  if (index >= r.curves.size() || curve.empty())
    throw std::invalid_argument("with_guide_replaced: no guide " + std::to_string(index));
  r.curves[index] = curve;
  if (root) set_root(r, index, *root);
  return set_of(guides, r);
}

GuideSetData with_guides_removed(const GuideSetData& guides, std::vector<std::size_t> which) {
  const std::set<std::size_t> gone(which.begin(), which.end());
  const GuideRows all = rows_of(guides);
  GuideRows kept;
  for (std::size_t i = 0; i < all.curves.size(); ++i) {
    if (gone.count(i)) continue;
    kept.curves.push_back(all.curves[i]);
    kept.faces.push_back(all.faces[i]);
    kept.barycentric.push_back(all.barycentric[i]);
    kept.colors.push_back(all.colors[i]);
    kept.normals.push_back(all.normals[i]);
  }
  return set_of(guides, kept);
}

GuideSetData with_guide_color(const GuideSetData& guides, std::size_t index,
                              const Eigen::Vector3f& color) {
  GuideRows r = rows_of(guides);
  if (index >= r.curves.size())
    throw std::invalid_argument("with_guide_color: no guide " + std::to_string(index));
  r.colors[index] = color;
  return set_of(guides, r);
}

GuideSetData with_guides_mirrored(const GuideSetData& guides, const std::vector<std::size_t>& which,
                                  const RegionSurface& scalp, float plane_x) {
  GuideRows r = rows_of(guides);
  const std::size_t original = r.curves.size();
  for (std::size_t i : std::set<std::size_t>(which.begin(), which.end())) {
    if (i >= original) continue;
    Polyline m = r.curves[i];
    if (std::abs(m[0].x() - plane_x) < 2e-3f) continue;
    for (Eigen::Vector3f& p : m) p.x() = 2.f * plane_x - p.x();
    const auto root = scalp.snap(m[0]);
    if (!root) continue;
    // Keep the mirrored shape, moved so it starts on the scalp.
    const Eigen::Vector3f shift = root->position - m[0];
    for (Eigen::Vector3f& p : m) p += shift;
    r.curves.push_back(m);
    r.faces.push_back(-1);
    r.barycentric.emplace_back();
    r.colors.push_back(r.colors[i]);
    r.normals.emplace_back();
    set_root(r, r.curves.size() - 1, *root);
  }
  return set_of(guides, r);
}

}  // namespace ss::groom
