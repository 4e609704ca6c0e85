#include "core/geom/surface_query.hpp"

#include "core/geom/closest_point.hpp"

#include <embree3/rtcore.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <mutex>
#include <stdexcept>
#include <string>

namespace ss::geom {

namespace {

using Vec3 = Eigen::Vector3f;

constexpr float kInf = std::numeric_limits<float>::infinity();

// One Embree device for the process: devices own thread pools and are costly to create, and a
// device may serve any number of scenes.
std::shared_ptr<RTCDeviceTy> shared_device() {
  static std::mutex mutex;
  static std::weak_ptr<RTCDeviceTy> cached;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto device = cached.lock()) return device;
  RTCDevice raw = rtcNewDevice(nullptr);
  if (!raw)
    throw std::runtime_error("SurfaceQuery: Embree device creation failed (error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  std::shared_ptr<RTCDeviceTy> device(raw, [](RTCDevice d) { rtcReleaseDevice(d); });
  cached = device;
  return device;
}

void check_device(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE)
    throw std::runtime_error(std::string("SurfaceQuery: Embree error ") +
                             std::to_string(static_cast<int>(error)) + " in " + what);
}

// Three well-separated directions, none along an axis or a grid diagonal, so that meshes made
// on grids (marching cubes) rarely present an edge to all three rays of a point.
const Vec3 kParityDirections[3] = {Vec3(0.5257311f, 0.6881910f, 0.5000000f).normalized(),
                                   Vec3(-0.7236068f, 0.2628655f, 0.6381966f).normalized(),
                                   Vec3(0.2763932f, -0.4253254f, 0.8618034f).normalized()};

}  // namespace

namespace {

// The Embree geometry of one mesh and what queries need to report faces.
struct Entry {
  SurfaceMesh source;
  RTCGeometry geometry = nullptr;  // our reference; the scene holds another while attached
  unsigned geom_id = RTC_INVALID_GEOMETRY_ID;
  const float* vertices = nullptr;    // world positions, 3 floats per vertex (Embree buffer)
  const unsigned* indices = nullptr;  // 3 per primitive (Embree buffer)
  std::vector<int> face_of_prim;      // primitive -> face index of the mesh
  bool closed = false;

  Vec3 corner(unsigned prim, int c) const {
    const float* v = vertices + 3 * static_cast<std::size_t>(indices[3 * prim + c]);
    return Vec3(v[0], v[1], v[2]);
  }
};

// Geometry id -> entry, shared by the queries and their Embree callbacks.
struct Tables {
  std::vector<Entry> entries;      // in the caller's order
  std::vector<int> entry_of_geom;  // Embree geometry id -> index into entries, -1 when none

  const Entry* find(unsigned geom_id, int* index) const {
    if (geom_id >= entry_of_geom.size()) return nullptr;
    const int i = entry_of_geom[geom_id];
    if (i < 0) return nullptr;
    if (index) *index = i;
    return &entries[static_cast<std::size_t>(i)];
  }
};

void fill_hit(const Entry& e, int mesh, unsigned prim, const Vec3& w, SurfaceHit* hit) {
  const Vec3 a = e.corner(prim, 0), b = e.corner(prim, 1), c = e.corner(prim, 2);
  hit->mesh = mesh;
  hit->tag = e.source.tag;
  hit->face = e.face_of_prim[prim];
  hit->barycentric = w;
  hit->point = w.x() * a + w.y() * b + w.z() * c;
  const Vec3 n = (b - a).cross(c - a);
  const float len = n.norm();
  hit->normal = len > 0 ? Vec3(n / len) : Vec3::Zero();
}

}  // namespace

struct SurfaceQuery::Impl {
  std::shared_ptr<RTCDeviceTy> device;
  RTCScene scene = nullptr;
  Tables tables;
  std::size_t face_total = 0;

  Impl() : device(shared_device()) {
    scene = rtcNewScene(device.get());
    if (!scene) check_device(device.get(), "rtcNewScene");
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitScene(scene);
    check_device(device.get(), "rtcCommitScene");
  }
  ~Impl() {
    for (Entry& e : tables.entries)
      if (e.geometry) rtcReleaseGeometry(e.geometry);
    if (scene) rtcReleaseScene(scene);
  }

  // Builds the Embree geometry of one entry (world-space copy of the mesh).
  void build(Entry& e) {
    e.face_of_prim.clear();
    e.closed = false;
    const MeshData* data = e.source.mesh.get();
    if (!data || data->mesh.n_faces() == 0) return;
    if (!e.source.transform.allFinite())
      throw std::invalid_argument("SurfaceQuery: non-finite mesh transform");
    const TriMesh& mesh = data->mesh;
    const std::size_t nv = mesh.n_vertices();
    const auto faces = mesh.faces();
    const auto nf = static_cast<std::size_t>(std::distance(faces.begin(), faces.end()));
    bool boundary = false;
    for (const auto heh : mesh.halfedges())
      if (mesh.is_boundary(heh)) {
        boundary = true;
        break;
      }
    // Everything is checked before Embree sees it, so a bad mesh leaves no geometry behind.
    const Eigen::Matrix3f linear = e.source.transform.topLeftCorner<3, 3>();
    const Vec3 shift = e.source.transform.topRightCorner<3, 1>();
    std::vector<Vec3> world(nv, Vec3::Zero());
    for (const auto vh : mesh.vertices()) {
      const auto& q = mesh.point(vh);
      const Vec3 p = linear * Vec3(q[0], q[1], q[2]) + shift;
      if (!p.allFinite())
        throw std::invalid_argument("SurfaceQuery: mesh vertex " + std::to_string(vh.idx()) +
                                    " is not finite");
      world[static_cast<std::size_t>(vh.idx())] = p;
    }
    RTCGeometry geom = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom) check_device(device.get(), "rtcNewGeometry");
    e.geometry = geom;
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nf));
    if (!vb || !ib) check_device(device.get(), "rtcSetNewGeometryBuffer");
    for (std::size_t v = 0; v < nv; ++v) {
      vb[3 * v] = world[v].x();
      vb[3 * v + 1] = world[v].y();
      vb[3 * v + 2] = world[v].z();
    }
    e.face_of_prim.reserve(nf);
    std::size_t prim = 0;
    for (const auto fh : mesh.faces()) {
      int c = 0;
      unsigned idx[3] = {0, 0, 0};
      for (const auto vh : mesh.fv_range(fh)) {
        if (c < 3) idx[c] = static_cast<unsigned>(vh.idx());
        ++c;
      }
      std::copy(idx, idx + 3, ib + 3 * prim);
      e.face_of_prim.push_back(fh.idx());
      ++prim;
    }
    rtcCommitGeometry(geom);
    e.vertices = vb;
    e.indices = ib;
    e.closed = !boundary;
    e.geom_id = rtcAttachGeometry(scene, geom);
    check_device(device.get(), "rtcAttachGeometry");
  }

  void release(Entry& e) {
    if (!e.geometry) return;
    if (e.geom_id != RTC_INVALID_GEOMETRY_ID) rtcDetachGeometry(scene, e.geom_id);
    rtcReleaseGeometry(e.geometry);
    e.geometry = nullptr;
    e.geom_id = RTC_INVALID_GEOMETRY_ID;
  }
};

std::vector<SurfaceMesh> scene_surfaces(const Scene& scene, bool visible_only) {
  std::vector<SurfaceMesh> out;
  for (const NodeId id : scene.order()) {
    const Node* node = scene.find(id);
    if (!node || node->kind != NodeKind::Mesh || (visible_only && !node->visible)) continue;
    auto mesh = node->as<MeshData>();
    if (!mesh) continue;
    out.push_back({mesh, scene.world_matrix(id), id});
  }
  return out;
}

SurfaceQuery::SurfaceQuery() : impl_(std::make_unique<Impl>()) {}

SurfaceQuery::SurfaceQuery(std::vector<SurfaceMesh> meshes) : SurfaceQuery() {
  set_meshes(std::move(meshes));
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

std::size_t SurfaceQuery::set_meshes(std::vector<SurfaceMesh> meshes) {
  Impl& m = *impl_;
  std::vector<Entry> old = std::move(m.tables.entries);
  std::vector<bool> reused(old.size(), false);
  std::vector<Entry> next(meshes.size());
  std::size_t built = 0;
  try {
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      Entry& e = next[i];
      e.source = std::move(meshes[i]);
      for (std::size_t j = 0; j < old.size(); ++j) {
        if (reused[j] || old[j].source.mesh != e.source.mesh ||
            old[j].source.transform != e.source.transform)
          continue;
        const std::uint64_t tag = e.source.tag;
        e = std::move(old[j]);
        old[j].geometry = nullptr;
        e.source.tag = tag;
        reused[j] = true;
        break;
      }
      if (!e.geometry && e.source.mesh && e.source.mesh->mesh.n_faces() > 0) {
        m.build(e);
        ++built;
      }
    }
  } catch (...) {
    // Leave an empty but valid query behind: everything built so far is released.
    for (Entry& e : next) m.release(e);
    for (Entry& e : old) m.release(e);
    m.tables.entry_of_geom.clear();
    m.face_total = 0;
    rtcCommitScene(m.scene);
    throw;
  }
  for (Entry& e : old) m.release(e);
  m.tables.entries = std::move(next);
  m.tables.entry_of_geom.clear();
  m.face_total = 0;
  for (std::size_t i = 0; i < m.tables.entries.size(); ++i) {
    const Entry& e = m.tables.entries[i];
    if (!e.geometry) continue;
    if (e.geom_id >= m.tables.entry_of_geom.size())
      m.tables.entry_of_geom.resize(e.geom_id + 1, -1);
    m.tables.entry_of_geom[e.geom_id] = static_cast<int>(i);
    m.face_total += e.face_of_prim.size();
  }
  rtcCommitScene(m.scene);
  check_device(m.device.get(), "rtcCommitScene");
  return built;
}

std::size_t SurfaceQuery::sync(const Scene& scene, bool visible_only) {
  return set_meshes(scene_surfaces(scene, visible_only));
}

std::size_t SurfaceQuery::mesh_count() const {
  return impl_->tables.entries.size();
}

const SurfaceMesh& SurfaceQuery::mesh(std::size_t index) const {
  return impl_->tables.entries.at(index).source;
}

bool SurfaceQuery::is_closed(std::size_t index) const {
  const auto& e = impl_->tables.entries.at(index);
  return e.geometry && e.closed;
}

SurfaceHit SurfaceQuery::pick(const Vec3& origin, const Vec3& direction, float max_distance) const {
  SurfaceHit hit;
  const float len = direction.norm();
  if (impl_->face_total == 0 || !(len > 0) || !origin.allFinite() || !direction.allFinite() ||
      !(max_distance > 0))
    return hit;
  const Vec3 d = direction / len;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = max_distance;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  int index = -1;
  const Entry* e = impl_->tables.find(rh.hit.geomID, &index);
  if (!e) return hit;
  const Vec3 w(1.0f - rh.hit.u - rh.hit.v, rh.hit.u, rh.hit.v);
  fill_hit(*e, index, rh.hit.primID, w, &hit);
  hit.distance = rh.ray.tfar;
  // The reported point is the interpolated one; the ray point differs by rounding only.
  return hit;
}

namespace {

struct ClosestState {
  const Tables* tables = nullptr;
  Vec3 p;
  float best_d2 = kInf;
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = 0;
  Vec3 w = Vec3::Zero();
};

bool closest_point_callback(RTCPointQueryFunctionArguments* args) {
  auto* state = static_cast<ClosestState*>(args->userPtr);
  const Entry* e = state->tables->find(args->geomID, nullptr);
  if (!e) return false;
  const Vec3 a = e->corner(args->primID, 0), b = e->corner(args->primID, 1),
             c = e->corner(args->primID, 2);
  const Vec3 w = closest_point_barycentric(state->p, a, b, c);
  const float d2 = (w.x() * a + w.y() * b + w.z() * c - state->p).squaredNorm();
  // Ties keep the lower (geometry, primitive), so results do not depend on traversal order.
  const bool better =
      d2 < state->best_d2 ||
      (d2 == state->best_d2 &&
       (args->geomID < state->geom || (args->geomID == state->geom && args->primID < state->prim)));
  if (!better) return false;
  state->best_d2 = d2;
  state->geom = args->geomID;
  state->prim = args->primID;
  state->w = w;
  const float r = std::sqrt(d2);
  if (r < args->query->radius) {
    args->query->radius = r;
    return true;
  }
  return false;
}

}  // namespace

SurfaceHit SurfaceQuery::closest_point(const Vec3& p, float max_distance) const {
  SurfaceHit hit;
  if (impl_->face_total == 0 || !p.allFinite() || !(max_distance >= 0)) return hit;
  ClosestState state;
  state.tables = &impl_->tables;
  state.p = p;
  state.best_d2 = std::isfinite(max_distance) ? max_distance * max_distance : kInf;
  RTCPointQuery query;
  query.x = p.x();
  query.y = p.y();
  query.z = p.z();
  query.time = 0.0f;
  query.radius = max_distance;
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(impl_->scene, &query, &context, closest_point_callback, &state);
  int index = -1;
  const Entry* e = impl_->tables.find(state.geom, &index);
  if (!e) return hit;
  fill_hit(*e, index, state.prim, state.w, &hit);
  hit.distance = std::sqrt(state.best_d2);
  return hit;
}

namespace {

// An intersection context that records every candidate hit and rejects it, so traversal visits
// every crossing of the ray.
struct CollectContext {
  RTCIntersectContext context;  // first member: Embree hands back a pointer to it
  std::vector<SurfaceCrossing>* out = nullptr;
  const std::vector<int>* entry_of_geom = nullptr;
  int only_mesh = -1;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
  const auto* self = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    args->valid[i] = 0;
    const unsigned geom = RTCHitN_geomID(args->hit, args->N, i);
    if (geom >= self->entry_of_geom->size()) continue;
    const int mesh = (*self->entry_of_geom)[geom];
    if (mesh < 0 || (self->only_mesh >= 0 && mesh != self->only_mesh)) continue;
    SurfaceCrossing c;
    c.distance = RTCRayN_tfar(args->ray, args->N, i);
    c.mesh = mesh;
    c.face = static_cast<int>(RTCHitN_primID(args->hit, args->N, i));  // primitive for now
    self->out->push_back(c);
  }
}

}  // namespace

std::vector<SurfaceCrossing> SurfaceQuery::crossings(const Vec3& origin, const Vec3& direction,
                                                     float max_distance, int only_mesh) const {
  std::vector<SurfaceCrossing> out;
  const float len = direction.norm();
  if (impl_->face_total == 0 || !(len > 0) || !origin.allFinite() || !direction.allFinite() ||
      !(max_distance > 0))
    return out;
  const Vec3 d = direction / len;
  CollectContext ctx;
  rtcInitIntersectContext(&ctx.context);
  ctx.context.filter = collect_filter;
  ctx.out = &out;
  ctx.entry_of_geom = &impl_->tables.entry_of_geom;
  ctx.only_mesh = only_mesh;
  RTCRayHit rh;
  rh.ray.org_x = origin.x();
  rh.ray.org_y = origin.y();
  rh.ray.org_z = origin.z();
  rh.ray.dir_x = d.x();
  rh.ray.dir_y = d.y();
  rh.ray.dir_z = d.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = max_distance;
  rh.ray.time = 0.0f;
  rh.ray.mask = 0xffffffffu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx.context, &rh);
  // A primitive referenced from several BVH leaves reports its hit more than once.
  std::sort(out.begin(), out.end(), [](const SurfaceCrossing& a, const SurfaceCrossing& b) {
    return a.mesh != b.mesh ? a.mesh < b.mesh : a.face < b.face;
  });
  out.erase(std::unique(out.begin(), out.end(),
                        [](const SurfaceCrossing& a, const SurfaceCrossing& b) {
                          return a.mesh == b.mesh && a.face == b.face;
                        }),
            out.end());
  for (SurfaceCrossing& c : out)
    c.face = impl_->tables.entries[static_cast<std::size_t>(c.mesh)]
                 .face_of_prim[static_cast<std::size_t>(c.face)];
  std::sort(out.begin(), out.end(), [](const SurfaceCrossing& a, const SurfaceCrossing& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.mesh != b.mesh ? a.mesh < b.mesh : a.face < b.face;
  });
  return out;
}

bool SurfaceQuery::inside(const Vec3& p, std::size_t index) const {
  if (index >= impl_->tables.entries.size() || !is_closed(index) || !p.allFinite()) return false;
  int votes = 0;
  for (int r = 0; r < 3; ++r) {
    const auto hits = crossings(p, kParityDirections[r], kInf, static_cast<int>(index));
    votes += static_cast<int>(hits.size() & 1);
    if (votes >= 2 || votes + (2 - r) < 2) break;  // decided either way
  }
  return votes >= 2;
}

bool SurfaceQuery::inside(const Vec3& p) const {
  if (!p.allFinite()) return false;
  const std::size_t n = impl_->tables.entries.size();
  std::vector<int> votes(n, 0);
  for (int r = 0; r < 3; ++r) {
    const auto hits = crossings(p, kParityDirections[r], kInf);
    std::vector<int> parity(n, 0);
    for (const SurfaceCrossing& c : hits) parity[static_cast<std::size_t>(c.mesh)] ^= 1;
    for (std::size_t i = 0; i < n; ++i) votes[i] += parity[i];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (votes[i] >= 2 && is_closed(i)) return true;
  return false;
}

float SurfaceQuery::signed_distance(const Vec3& p) const {
  const SurfaceHit hit = closest_point(p);
  if (!hit.valid()) return kInf;
  return inside(p) ? -hit.distance : hit.distance;
}

}  // namespace ss::geom
