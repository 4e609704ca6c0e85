#include "core/dynamics/follow_strands.hpp"

#include "core/groom/fibre_interpolation.hpp"
#include "core/groom/scalp_sampling.hpp"
#include "core/simd/simd_level.hpp"

#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Vec3 = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3f;

constexpr int kMaxLanes = 8;

// Quaternions as (w, x, y, z) arrays.
struct Quat {
  float w = 1, x = 0, y = 0, z = 0;
};

Quat normalized(const Quat& q) {
  const float n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > 0)) return {};
  return {q.w / n, q.x / n, q.y / n, q.z / n};
}

// Smallest rotation taking unit a onto unit b.
Quat between(const Vec3& a, const Vec3& b) {
  const float c = a.dot(b);
  if (c < -1.0f + 1e-6f) {
    Vec3 axis = a.cross(std::abs(a.x()) < 0.9f ? Vec3::UnitX() : Vec3::UnitY()).normalized();
    return {0, axis.x(), axis.y(), axis.z()};
  }
  const Vec3 k = a.cross(b);
  return normalized({1.0f + c, k.x(), k.y(), k.z()});
}

using FloatVector = std::vector<float, Eigen::aligned_allocator<float>>;  // 16-byte aligned
// Segment counts are padded to whole rows of the widest SIMD value, so the per-strand loops
// read whole rows.
inline std::uint32_t padded(std::uint32_t n) {
  return (n + kMaxLanes - 1) / kMaxLanes * kMaxLanes;
}

// Rotation data of w guides (the SIMD width) for the per-frame pass, lane-minor like the
// simulator's: value (c, j) of lane l at (c * segs + j) * w + l.
struct GuideBlock {
  int n = 0;                  // points per lane
  int w = 4;                  // lanes
  int guide[kMaxLanes] = {};  // -1 for padding
  int count[kMaxLanes] = {};
  FloatVector ft;   // 9 rows: the root frame transposed (head to root frame), row-major
  FloatVector ul;   // 3 x (n - 1) rows: rest directions in the root frame
  FloatVector ci;   // 4 x (n - 1) rows: inverse rest rotation between consecutive segments
  FloatVector pos;  // 3 x n rows: scratch for the current points
  FloatVector rot;  // 4 x (n - 1) rows: scratch for the segment rotations
};

// Per guide, 4 x padded(segments) floats: component-major segment rotations (w, x, y, z).
struct RotationTable {
  float* rot = nullptr;
  const std::uint32_t* seg_offset = nullptr;
  const std::uint32_t* segments = nullptr;
  float* at(std::uint32_t g, int c) const {
    return rot + 4 * static_cast<std::size_t>(seg_offset[g]) +
           static_cast<std::size_t>(c) * padded(segments[g]);
  }
};

// Everything the interpolation of a strand reads.
struct FollowContext {
  const StrandSetData* rest = nullptr;
  const std::int32_t* self = nullptr;
  const StrandSetData* guide_rest = nullptr;
  const PointMatrix* guide_positions = nullptr;
  const PointMatrix* roots_world = nullptr;
  const std::array<std::uint32_t, 4>* nb = nullptr;
  const std::array<float, 4>* weight = nullptr;
  const std::uint32_t* guide_segments = nullptr;
  RotationTable table;
  const float *ex = nullptr, *ey = nullptr, *ez = nullptr;
  const std::uint32_t* seg_offset = nullptr;
  const Mat3* frame = nullptr;
  const Mat3* world_frame = nullptr;
  std::uint32_t max_segments = 0;
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  float* dst = nullptr;
  const BodyCollider* body = nullptr;  // null: no collisions
  float margin = 0;
};

}  // namespace

// The kernels for SSE2, AVX2 and AVX-512VL; kernels_for picks one from the CPU.
#define SS_KERNELS "core/dynamics/follow_kernels.inl"
#include "core/dynamics/simd_instances.inl"
#undef SS_KERNELS

namespace {

struct Kernels {
  int lanes = 4;
  void (*rotate)(GuideBlock&, const PointMatrix&, const StrandSetData&,
                 const RotationTable&) = lanes4::rotate_block;
  void (*follow)(const FollowContext&, std::size_t, std::size_t) = lanes4::follow_range;
};

// Eight lanes where the CPU has AVX2 (with AVX-512VL's registers where it has those), four
// otherwise. No multiply-add is fused, so all paths round every lane alike (and like the scalar
// code).
Kernels kernels_for(SimdLevel wanted) {
  Kernels k;
  const SimdLevel level = effective_simd_level(wanted);
  if (level >= SimdLevel::Avx512) {
    k.lanes = 8;
    k.rotate = lanes8x::rotate_block;
    k.follow = lanes8x::follow_range;
  } else if (level >= SimdLevel::Avx2) {
    k.lanes = 8;
    k.rotate = lanes8::rotate_block;
    k.follow = lanes8::follow_range;
  }
  return k;
}

// StrandFollower's argument checks, before any work.
void check_follower_args(const StrandSetData& rest, const std::vector<std::uint32_t>& guides,
                         const FollowOptions& options) {
  const std::string problem = rest.validate();
  if (!problem.empty()) throw std::invalid_argument("StrandFollower: " + problem);
  if (rest.strand_count() == 0) throw std::invalid_argument("StrandFollower: no strands");
  if (guides.empty()) throw std::invalid_argument("StrandFollower: no guides");
  if (options.neighbours < 1 || options.neighbours > 4)
    throw std::invalid_argument("StrandFollower: neighbours must be in [1, 4]");
  if (!std::isfinite(options.collision_margin) || options.collision_margin < 0)
    throw std::invalid_argument("StrandFollower: collision_margin must be finite and >= 0");
}

// Per strand, the index of the guide it is, else -1; refuses a guide beyond the S strands or
// listed twice.
std::vector<std::int32_t> guide_of_strand(std::size_t S, const std::vector<std::uint32_t>& guides) {
  std::vector<std::int32_t> self(S, -1);
  for (std::size_t g = 0; g < guides.size(); ++g) {
    if (guides[g] >= S)
      throw std::invalid_argument("StrandFollower: guide " + std::to_string(g) + " is strand " +
                                  std::to_string(guides[g]) + ", beyond the " + std::to_string(S) +
                                  " strands");
    if (self[guides[g]] >= 0)
      throw std::invalid_argument("StrandFollower: strand " + std::to_string(guides[g]) +
                                  " is listed as a guide twice");
    self[guides[g]] = static_cast<std::int32_t>(g);
  }
  return self;
}

// Every strand's root (the roots' centroid for an empty strand) and unit root normal, with
// stand-ins where the set has none: the first segment's direction, else away from the
// centroid, else +y. A warning counts the stand-ins.
void roots_and_normals(const StrandSetData& rest, PointMatrix* roots, PointMatrix* normals,
                       std::vector<std::string>* warnings) {
  const std::size_t S = rest.strand_count();
  Vec3 centroid = Vec3::Zero();
  std::size_t rooted = 0;
  for (std::size_t s = 0; s < S; ++s)
    if (rest.strand_size(s) > 0) {
      centroid += rest.root(s);
      ++rooted;
    }
  if (rooted == 0) throw std::invalid_argument("StrandFollower: every strand is empty");
  centroid /= static_cast<float>(rooted);
  const bool have_normals = rest.root_normals.rows() == static_cast<Eigen::Index>(S);
  std::size_t stand_ins = 0;
  normals->resize(static_cast<Eigen::Index>(S), 3);
  roots->resize(static_cast<Eigen::Index>(S), 3);
  for (std::size_t s = 0; s < S; ++s) {
    const Eigen::Index si = static_cast<Eigen::Index>(s);
    const Vec3 root = rest.strand_size(s) > 0 ? rest.root(s) : centroid;
    roots->row(si) = root.transpose();
    Vec3 n = have_normals ? Vec3(rest.root_normals.row(si).transpose()) : Vec3::Zero();
    if (!n.allFinite() || !(n.norm() > 1e-6f)) {
      ++stand_ins;
      n = Vec3::Zero();
      const std::uint32_t begin = rest.offsets[s], end = rest.offsets[s + 1];
      for (std::uint32_t i = begin + 1; i < end && !(n.norm() > 1e-6f); ++i)
        n = rest.positions.row(i).transpose() - root;
      if (!(n.norm() > 1e-6f)) n = root - centroid;
      if (!(n.norm() > 1e-6f)) n = Vec3::UnitY();
    }
    normals->row(si) = n.normalized().transpose();
  }
  if (stand_ins)
    warnings->push_back(std::to_string(stand_ins) +
                        (have_normals ? " strands have a zero or non-finite root normal"
                                      : " strands have no root normal (no scalp)") +
                        ": the direction of the first segment stands in");
}

// The guides' rest curves as a strand set of their own, with the root normals chosen above.
StrandSetData guide_rest_curves(const StrandSetData& rest, const std::vector<std::uint32_t>& guides,
                                const PointMatrix& normals) {
  const std::size_t G = guides.size();
  StrandSetData gr;
  gr.offsets.assign(1, 0);
  for (std::uint32_t s : guides) gr.offsets.push_back(gr.offsets.back() + rest.strand_size(s));
  gr.positions.resize(gr.offsets.back(), 3);
  gr.root_normals.resize(static_cast<Eigen::Index>(G), 3);
  for (std::size_t g = 0; g < G; ++g) {
    const std::uint32_t s = guides[g];
    gr.positions.middleRows(gr.offsets[g], rest.strand_size(s)) =
        rest.positions.middleRows(rest.offsets[s], rest.strand_size(s));
    gr.root_normals.row(static_cast<Eigen::Index>(g)) = normals.row(s);
  }
  return gr;
}

// Per strand its neighbour guides, weights (inverse squared distance) and rest root frame; a
// guide follows itself alone.
groom::FibreBinding bind_to_guides(const PointMatrix& roots, const PointMatrix& normals,
                                   const std::vector<std::uint32_t>& guides, int neighbours,
                                   const std::vector<std::int32_t>& self) {
  const std::size_t S = self.size(), G = guides.size();
  const groom::ScalpFrameField field = groom::fit_scalp_frame_field(roots);
  groom::ScalpSamples samples;
  samples.positions = roots;
  samples.normals = normals;
  samples.faces.assign(S, -1);
  samples.barycentric = PointMatrix::Zero(static_cast<Eigen::Index>(S), 3);
  PointMatrix guide_roots(static_cast<Eigen::Index>(G), 3);
  for (std::size_t g = 0; g < G; ++g)
    guide_roots.row(static_cast<Eigen::Index>(g)) = roots.row(guides[g]);
  groom::BindingOptions bo;
  bo.weighting = groom::FibreWeighting::InverseSquaredDistance;
  bo.neighbours = neighbours;
  groom::FibreBinding binding = groom::bind_fibres(samples, guide_roots, field, bo);
  for (std::size_t s = 0; s < S; ++s)
    if (self[s] >= 0) {
      binding.guides[s].fill(static_cast<std::uint32_t>(self[s]));
      binding.weights[s] = {1.0f, 0.0f, 0.0f, 0.0f};
    }
  return binding;
}

// Every strand's rest segments in its root frame, as padded rows per strand (offsets in
// *seg_offset, zero padding); *max_segments the most segments of a strand.
void rest_segments_in_root_frames(const StrandSetData& rest, const std::vector<Mat3>& frame,
                                  std::vector<std::uint32_t>* seg_offset, FloatVector* ex,
                                  FloatVector* ey, FloatVector* ez, std::uint32_t* max_segments) {
  const std::size_t S = rest.strand_count();
  seg_offset->resize(S + 1);
  std::uint32_t total = 0;
  for (std::size_t s = 0; s < S; ++s) {
    (*seg_offset)[s] = total;
    const std::uint32_t n = rest.strand_size(s);
    const std::uint32_t segs = n > 0 ? n - 1 : 0;
    total += padded(segs);
    *max_segments = std::max(*max_segments, segs);
  }
  (*seg_offset)[S] = total;
  ex->assign(total, 0.0f);
  ey->assign(total, 0.0f);
  ez->assign(total, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 256), [&](const auto& r) {
    for (std::size_t s = r.begin(); s < r.end(); ++s) {
      const Mat3 ft = frame[s].transpose();
      const std::uint32_t begin = rest.offsets[s];
      const std::uint32_t n = rest.strand_size(s);
      const std::uint32_t o = (*seg_offset)[s];
      for (std::uint32_t j = 0; j + 1 < n; ++j) {
        const Vec3 e =
            ft * (rest.positions.row(begin + j + 1) - rest.positions.row(begin + j)).transpose();
        (*ex)[o + j] = e.x();
        (*ey)[o + j] = e.y();
        (*ez)[o + j] = e.z();
      }
    }
  });
}

// The guides' segment counts and padded offsets into the rotation table, and the table at the
// identity until the first update (and in the padding).
void guide_rotation_table(const StrandSetData& rest, const std::vector<std::uint32_t>& guides,
                          std::vector<std::uint32_t>* seg_offset,
                          std::vector<std::uint32_t>* segments, FloatVector* rot) {
  const std::size_t G = guides.size();
  seg_offset->resize(G + 1);
  segments->resize(G);
  std::uint32_t gtotal = 0;
  for (std::size_t g = 0; g < G; ++g) {
    (*seg_offset)[g] = gtotal;
    const std::uint32_t n = rest.strand_size(guides[g]);
    (*segments)[g] = n > 0 ? n - 1 : 0;
    gtotal += padded((*segments)[g]);
  }
  (*seg_offset)[G] = gtotal;
  rot->assign(4 * static_cast<std::size_t>(gtotal), 0.0f);
  for (std::size_t g = 0; g < G; ++g) {
    float* w = rot->data() + 4 * static_cast<std::size_t>((*seg_offset)[g]);
    std::fill(w, w + padded((*segments)[g]), 1.0f);
  }
}

// The guides in blocks of `lanes` for the rotation pass (the last block padded with its first
// guide): per lane the root frame, the rest directions in it and the inverse rest rotations
// between consecutive segments.
std::vector<GuideBlock> guide_blocks(const StrandSetData& rest,
                                     const std::vector<std::uint32_t>& guides,
                                     const std::vector<Mat3>& frame, int lanes) {
  const std::size_t G = guides.size();
  const int W = lanes;
  std::vector<GuideBlock> blocks;
  for (std::size_t start = 0; start < G; start += static_cast<std::size_t>(W)) {
    GuideBlock b;
    b.w = W;
    const std::size_t end = std::min(G, start + static_cast<std::size_t>(W));
    for (std::size_t g = start; g < end; ++g)
      b.n = std::max(b.n, static_cast<int>(rest.strand_size(guides[g])));
    b.n = std::max(b.n, 2);
    const std::size_t segs = static_cast<std::size_t>(b.n - 1);
    const std::size_t w = static_cast<std::size_t>(W);
    b.ft.assign(9 * w, 0.0f);
    b.ul.assign(3 * segs * w, 0.0f);
    b.ci.assign(4 * segs * w, 0.0f);
    b.pos.assign(3 * static_cast<std::size_t>(b.n) * w, 0.0f);
    b.rot.assign(4 * segs * w, 0.0f);
    for (int l = 0; l < W; ++l) {
      const std::size_t gi = start + static_cast<std::size_t>(l);
      const bool real = gi < end;
      const std::size_t g = real ? gi : start;
      b.guide[l] = real ? static_cast<int>(g) : -1;
      const std::uint32_t s = guides[g];
      const int count = static_cast<int>(rest.strand_size(s));
      b.count[l] = count;
      const Mat3 ft = frame[s].transpose();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) b.ft[static_cast<std::size_t>((3 * r + c) * W + l)] = ft(r, c);
      Vec3 prev_dir = Vec3::UnitZ();  // the scalp normal, in the root frame
      for (std::size_t j = 0; j < segs; ++j) {
        Vec3 d = Vec3::Zero();
        if (static_cast<int>(j) + 1 < count) {
          const std::uint32_t at = rest.offsets[s] + static_cast<std::uint32_t>(j);
          d = ft * (rest.positions.row(at + 1) - rest.positions.row(at)).transpose();
        }
        const float dn = d.norm();
        const Vec3 u = dn > 1e-9f ? Vec3(d / dn) : prev_dir;
        Quat inv;
        if (j > 0) {
          const Quat q = between(prev_dir, u);
          inv = {q.w, -q.x, -q.y, -q.z};
        }
        for (int c = 0; c < 3; ++c)
          b.ul[(static_cast<std::size_t>(c) * segs + j) * w + static_cast<std::size_t>(l)] = u[c];
        const float qc[4] = {inv.w, inv.x, inv.y, inv.z};
        for (int c = 0; c < 4; ++c)
          b.ci[(static_cast<std::size_t>(c) * segs + j) * w + static_cast<std::size_t>(l)] = qc[c];
        prev_dir = u;
      }
    }
    blocks.push_back(std::move(b));
  }
  return blocks;
}

}  // namespace

struct StrandFollower::Impl {
  Kernels kernels;
  FollowOptions options;
  std::shared_ptr<const BodyCollider> collider;
  StrandSetData rest;
  std::vector<std::uint32_t> guides;
  StrandSetData guide_rest;
  std::vector<std::string> warnings;

  // Per strand.
  std::vector<std::array<std::uint32_t, 4>> nb;
  std::vector<std::array<float, 4>> weight;
  std::vector<std::int32_t> self;         // guide index of a strand that is a guide, else -1
  std::vector<Mat3> frame;                // rest root frame (columns in head coordinates)
  std::vector<std::uint32_t> seg_offset;  // padded per strand
  FloatVector ex, ey, ez;                 // rest segments in the root frame, zero padding
  PointMatrix normals;                    // unit rest root normals
  std::uint32_t max_segments = 0;

  // Per guide.
  std::vector<std::uint32_t> guide_seg_offset, guide_segments;
  std::vector<GuideBlock> blocks;
  // Per guide 4 x padded(segments): component-major segment rotations, identity padding.
  FloatVector rot;
  PointMatrix guide_positions;

  // Pose.
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  std::vector<Mat3> world_frame;
  PointMatrix roots_world, normals_world;
};

StrandFollower::StrandFollower(const StrandSetData& rest, const std::vector<std::uint32_t>& guides,
                               const FollowOptions& options,
                               std::shared_ptr<const BodyCollider> collider)
    : impl_(std::make_unique<Impl>()) {
  check_follower_args(rest, guides, options);
  Impl& m = *impl_;
  m.kernels = kernels_for(options.simd);
  m.options = options;
  m.collider = collider && !collider->empty() ? std::move(collider) : nullptr;
  m.rest = rest;
  m.guides = guides;
  m.self = guide_of_strand(rest.strand_count(), guides);
  PointMatrix roots;
  roots_and_normals(rest, &roots, &m.normals, &m.warnings);
  m.guide_rest = guide_rest_curves(rest, guides, m.normals);
  m.guide_positions = m.guide_rest.positions;
  groom::FibreBinding binding =
      bind_to_guides(roots, m.normals, guides, options.neighbours, m.self);
  m.nb = std::move(binding.guides);
  m.weight = std::move(binding.weights);
  m.frame = std::move(binding.frames);
  rest_segments_in_root_frames(rest, m.frame, &m.seg_offset, &m.ex, &m.ey, &m.ez, &m.max_segments);
  guide_rotation_table(rest, guides, &m.guide_seg_offset, &m.guide_segments, &m.rot);
  m.blocks = guide_blocks(rest, guides, m.frame, m.kernels.lanes);
  m.world_frame = m.frame;
  m.roots_world = roots;
  m.normals_world = m.normals;
  set_pose({});
}

StrandFollower::~StrandFollower() = default;
StrandFollower::StrandFollower(StrandFollower&&) noexcept = default;
StrandFollower& StrandFollower::operator=(StrandFollower&&) noexcept = default;

std::size_t StrandFollower::strand_count() const {
  return impl_->rest.strand_count();
}
std::size_t StrandFollower::guide_count() const {
  return impl_->guides.size();
}
const std::vector<std::uint32_t>& StrandFollower::guides() const {
  return impl_->guides;
}
const StrandSetData& StrandFollower::guide_rest() const {
  return impl_->guide_rest;
}
const std::vector<std::string>& StrandFollower::warnings() const {
  return impl_->warnings;
}
const std::array<std::uint32_t, 4>& StrandFollower::strand_guides(std::size_t s) const {
  return impl_->nb.at(s);
}
const std::array<float, 4>& StrandFollower::strand_weights(std::size_t s) const {
  return impl_->weight.at(s);
}

void StrandFollower::set_pose(const anim::RigidPose& pose) {
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite())
    throw std::invalid_argument("StrandFollower::set_pose: non-finite pose");
  Impl& m = *impl_;
  m.R = pose.matrix();
  m.t = pose.translation;
  const std::size_t S = m.rest.strand_count();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 1024), [&](const auto& r) {
    for (std::size_t s = r.begin(); s < r.end(); ++s) {
      const Eigen::Index si = static_cast<Eigen::Index>(s);
      m.world_frame[s] = m.R * m.frame[s];
      if (m.rest.strand_size(s) > 0)
        m.roots_world.row(si) = anim::transform_point(m.R, m.t, m.rest.root(s)).transpose();
      m.normals_world.row(si) = (m.R * m.normals.row(si).transpose()).transpose();
    }
  });
}

void StrandFollower::update_guides(const PointMatrix& guide_positions) {
  Impl& m = *impl_;
  if (guide_positions.rows() != m.guide_rest.positions.rows())
    throw std::invalid_argument(
        "StrandFollower::update_guides: " + std::to_string(guide_positions.rows()) +
        " points for guides of " + std::to_string(m.guide_rest.positions.rows()));
  m.guide_positions = guide_positions;
  const StrandSetData& gr = m.guide_rest;
  const RotationTable table{m.rot.data(), m.guide_seg_offset.data(), m.guide_segments.data()};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.blocks.size(), 1), [&](const auto& r) {
    for (std::size_t bi = r.begin(); bi < r.end(); ++bi)
      m.kernels.rotate(m.blocks[bi], guide_positions, gr, table);
  });
}

void StrandFollower::interpolate(StrandSetData& out) const {
  const Impl& m = *impl_;
  const StrandSetData& rest = m.rest;
  const std::size_t S = rest.strand_count();
  if (out.offsets != rest.offsets || out.positions.rows() != rest.positions.rows()) {
    out.offsets = rest.offsets;
    out.positions.resize(rest.positions.rows(), 3);
    out.colors = rest.colors;
    out.thickness = rest.thickness;
  }
  out.root_normals = m.normals_world;
  const geom::ScalarGrid* grid = m.options.collide && m.collider ? &m.collider->distance : nullptr;
  const float margin = m.options.collision_margin;
  const Mat3& R = m.R;
  const Vec3& t = m.t;
  float* const dst = out.positions.data();
  FollowContext ctx;
  ctx.rest = &rest;
  ctx.self = m.self.data();
  ctx.guide_rest = &m.guide_rest;
  ctx.guide_positions = &m.guide_positions;
  ctx.roots_world = &m.roots_world;
  ctx.nb = m.nb.data();
  ctx.weight = m.weight.data();
  ctx.guide_segments = m.guide_segments.data();
  ctx.table = RotationTable{const_cast<float*>(m.rot.data()), m.guide_seg_offset.data(),
                            m.guide_segments.data()};
  ctx.ex = m.ex.data();
  ctx.ey = m.ey.data();
  ctx.ez = m.ez.data();
  ctx.seg_offset = m.seg_offset.data();
  ctx.frame = m.frame.data();
  ctx.world_frame = m.world_frame.data();
  ctx.max_segments = m.max_segments;
  ctx.R = R;
  ctx.t = t;
  ctx.dst = dst;
  ctx.body = grid ? m.collider.get() : nullptr;
  ctx.margin = margin;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 64),
                    [&](const auto& r) { m.kernels.follow(ctx, r.begin(), r.end()); });
}

}  // namespace ss::dynamics
