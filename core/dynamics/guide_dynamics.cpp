#include "core/dynamics/guide_dynamics.hpp"

#include "core/simd/simd_level.hpp"

#include <immintrin.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Vec3 = Eigen::Vector3f;
using Clock = std::chrono::steady_clock;

constexpr int kMaxLanes = 8;

// Per-point arrays of a block of w guides (the SIMD width), each n * w floats, point-major
// (point i of lane l at i * w + l), so one SIMD value holds a point of every guide of the block.
enum Field {
  kX,
  kY,
  kZ,  // position, head coordinates
  kWX,
  kWY,
  kWZ,  // world velocity in head axes
  kRX,
  kRY,
  kRZ,  // rest position
  kUX,
  kUY,
  kUZ,  // rest direction of the segment ending at the point (0 for none)
  kLen,
  kInvLen,  // rest length of that segment and its inverse (0 for zero length)
  kKG,
  kKL,     // global and local shape fractions for the current substep length
  kFixed,  // 1 for pinned points
  kBX,
  kBY,
  kBZ,  // the point's previous world position in the new head frame
  kDX,
  kDY,
  kDZ,  // follow-the-leader correction of this substep
  kCX,
  kCY,
  kCZ,  // contact normal (0 when not in contact)
  kOX,
  kOY,
  kOZ,     // position at the start of the substep
  kClear,  // lower bound of the distance to the collision margin (< 0: unknown)
  kFields
};

struct Block {
  int n = 0;                  // points per lane (the longest guide of the block)
  int w = 4;                  // lanes
  int guide[kMaxLanes] = {};  // guide of each lane, -1 for padding
  int count[kMaxLanes] = {};  // points of that guide
  std::vector<float, Eigen::aligned_allocator<float>> data;  // kFields arrays, 16-byte aligned
  float* f(int field) {
    return data.data() + static_cast<std::size_t>(field) * static_cast<std::size_t>(n) *
                             static_cast<std::size_t>(w);
  }
};

struct Substep {
  float R[9];  // head(s-1) to head(s) rotation, row-major
  float T[3];  // and translation
  float G[3];  // gravity in head(s) axes times dt^2
};

struct Constants {
  float dt = 0, inv_dt = 0, carry = 0;  // carry = dt exp(-damping dt)
  float ftl = 0, friction = 0, max_speed = 0, margin = 0;
  float max_step = 0;  // max_speed dt
};

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

// The kernels for SSE2, AVX2 and AVX-512VL; which one runs is decided per simulator from the CPU.
#define SS_KERNELS "core/dynamics/guide_kernels.inl"
#include "core/dynamics/simd_instances.inl"
#undef SS_KERNELS

namespace {

using SimulateBlock = void (*)(Block&, const Substep*, int, const Constants&, const BodyCollider*,
                               double*, double*);

// Eight lanes where the CPU has AVX2, four otherwise. FMA is left out on purpose: without it
// no multiply-add is fused, so all paths round every lane alike (and like the scalar code).
int lane_count(SimdLevel wanted) {
  return effective_simd_level(wanted) >= SimdLevel::Avx2 ? 8 : 4;
}
SimulateBlock kernel_for(SimdLevel wanted) {
  const SimdLevel level = effective_simd_level(wanted);
  if (level >= SimdLevel::Avx512) return lanes8x::simulate_block;
  if (level >= SimdLevel::Avx2) return lanes8::simulate_block;
  return lanes4::simulate_block;
}

}  // namespace

StageTimes& StageTimes::operator+=(const StageTimes& o) {
  root_transform_ms += o.root_transform_ms;
  guide_sim_ms += o.guide_sim_ms;
  collisions_ms += o.collisions_ms;
  follow_ms += o.follow_ms;
  return *this;
}

std::string check_dynamics_params(const DynamicsParams& p) {
  const auto finite_nonneg = [](float v) { return std::isfinite(v) && v >= 0; };
  if (p.substeps < 1 || p.substeps > 64) return "substeps must be in [1, 64]";
  if (!p.gravity.allFinite()) return "gravity must be finite";
  if (!finite_nonneg(p.damping)) return "damping must be finite and >= 0";
  if (!(p.ftl_damping >= 0 && p.ftl_damping <= 1)) return "ftl_damping must be in [0, 1]";
  for (const StiffnessCurve* s : {&p.global_shape, &p.local_shape}) {
    if (!(s->root >= 0) || !(s->tip >= 0) || std::isnan(s->root) || std::isnan(s->tip))
      return "stiffness rates must be >= 0 (infinity pins to the rest shape)";
    if (std::isinf(s->root) != std::isinf(s->tip))
      return "a stiffness curve must be infinite at both ends or at neither";
    if (!(s->exponent > 0) || !std::isfinite(s->exponent))
      return "stiffness exponents must be finite and positive";
  }
  if (!(p.max_speed > 0) || std::isnan(p.max_speed)) return "max_speed must be positive";
  if (!finite_nonneg(p.collision_margin)) return "collision_margin must be finite and >= 0";
  if (!(p.friction >= 0 && p.friction <= 1)) return "friction must be in [0, 1]";
  if (!(p.teleport_distance > 0) || std::isnan(p.teleport_distance))
    return "teleport_distance must be positive";
  if (!(p.teleport_angle > 0) || std::isnan(p.teleport_angle))
    return "teleport_angle must be positive";
  return "";
}

std::vector<std::uint32_t> select_guides(const StrandSetData& strands, std::size_t count) {
  const std::string problem = strands.validate();
  if (!problem.empty()) throw std::invalid_argument("select_guides: " + problem);
  std::vector<std::uint32_t> eligible;
  for (std::size_t s = 0; s < strands.strand_count(); ++s)
    if (strands.strand_size(s) >= 2) eligible.push_back(static_cast<std::uint32_t>(s));
  const std::size_t E = eligible.size();
  count = std::min(count, E);
  std::vector<std::uint32_t> picked;
  if (count == 0) return picked;
  std::vector<Vec3> roots(E);
  for (std::size_t e = 0; e < E; ++e) roots[e] = strands.root(eligible[e]);
  std::size_t first = 0;
  for (std::size_t e = 1; e < E; ++e)
    if (roots[e].y() > roots[first].y()) first = e;
  picked.reserve(count);
  picked.push_back(eligible[first]);
  std::vector<float> gap(E, std::numeric_limits<float>::infinity());
  std::size_t last = first;
  while (picked.size() < count) {
    const Vec3 q = roots[last];
    std::size_t best = 0;
    float best_gap = -1;
    for (std::size_t e = 0; e < E; ++e) {
      gap[e] = std::min(gap[e], (roots[e] - q).squaredNorm());
      if (gap[e] > best_gap) {
        best_gap = gap[e];
        best = e;
      }
    }
    if (best_gap <= 0) break;  // only duplicates of picked roots remain
    picked.push_back(eligible[best]);
    last = best;
  }
  return picked;
}

struct GuideSimulator::Impl {
  int lanes = 4;
  SimulateBlock kernel = nullptr;
  DynamicsParams params;
  std::shared_ptr<const BodyCollider> collider;
  StrandSetData rest;
  std::vector<std::string> warnings;
  std::vector<Block> blocks;
  PointMatrix positions, previous;
  anim::RigidPose pose, previous_pose;
  Vec3 root_centroid = Vec3::Zero();
  double stiffness_dt = -1;
  std::vector<double> sim_ms, col_ms;

  void set_stiffness(double dt) {
    if (dt == stiffness_dt) return;
    stiffness_dt = dt;
    for (Block& b : blocks) {
      float* kg = b.f(kKG);
      float* kl = b.f(kKL);
      for (int l = 0; l < b.w; ++l) {
        const int count = b.count[l];
        for (int i = 0; i < b.n; ++i) {
          const float t =
              count > 1 ? std::min(1.0f, static_cast<float>(i) / static_cast<float>(count - 1)) : 0;
          const auto fraction = [&](const StiffnessCurve& curve) {
            const double rate = curve.at(t);
            return static_cast<float>(std::isinf(rate) ? 1.0 : 1.0 - std::exp(-rate * dt));
          };
          kg[i * b.w + l] = fraction(params.global_shape);
          kl[i * b.w + l] = fraction(params.local_shape);
        }
      }
    }
  }

  // The block's guides into `positions` (rows of different blocks never overlap).
  void export_block(Block& b) {
    const float* x = b.f(kX);
    const float* y = b.f(kY);
    const float* z = b.f(kZ);
    for (int l = 0; l < b.w; ++l) {
      if (b.guide[l] < 0) continue;
      const std::uint32_t begin = rest.offsets[static_cast<std::size_t>(b.guide[l])];
      for (int i = 0; i < b.count[l]; ++i) {
        const Eigen::Index row = static_cast<Eigen::Index>(begin) + i;
        positions(row, 0) = x[i * b.w + l];
        positions(row, 1) = y[i * b.w + l];
        positions(row, 2) = z[i * b.w + l];
      }
    }
  }

  void rest_state() {
    for (Block& b : blocks) {
      const std::size_t m = static_cast<std::size_t>(b.n) * static_cast<std::size_t>(b.w);
      std::copy(b.f(kRX), b.f(kRX) + m, b.f(kX));
      std::copy(b.f(kRY), b.f(kRY) + m, b.f(kY));
      std::copy(b.f(kRZ), b.f(kRZ) + m, b.f(kZ));
      for (int f : {kWX, kWY, kWZ, kDX, kDY, kDZ, kCX, kCY, kCZ})
        std::fill(b.f(f), b.f(f) + m, 0.0f);
      std::fill(b.f(kClear), b.f(kClear) + m, -1.0f);
    }
  }
};

GuideSimulator::GuideSimulator(const StrandSetData& rest, const DynamicsParams& params,
                               std::shared_ptr<const BodyCollider> collider)
    : impl_(std::make_unique<Impl>()) {
  const std::string problem = rest.validate();
  if (!problem.empty()) throw std::invalid_argument("GuideSimulator: " + problem);
  if (rest.strand_count() == 0) throw std::invalid_argument("GuideSimulator: no guides");
  const std::string bad = check_dynamics_params(params);
  if (!bad.empty()) throw std::invalid_argument("GuideSimulator: " + bad);
  Impl& m = *impl_;
  m.lanes = lane_count(params.simd);
  m.kernel = kernel_for(params.simd);
  m.params = params;
  m.collider = collider && !collider->empty() ? std::move(collider) : nullptr;
  m.rest = rest;
  const std::size_t G = rest.strand_count();

  // Guides of similar length share a block, so little of a block is padding.
  std::vector<std::uint32_t> order(G);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return rest.strand_size(a) < rest.strand_size(b);
  });
  const int pin = params.pin_root_segment ? 2 : 1;
  std::size_t zero_segments = 0, single = 0, empty = 0;
  Vec3 centroid = Vec3::Zero();
  std::size_t rooted = 0;
  const int W = m.lanes;
  for (std::size_t start = 0; start < G; start += static_cast<std::size_t>(W)) {
    Block b;
    b.w = W;
    const std::size_t end = std::min(G, start + static_cast<std::size_t>(W));
    for (std::size_t k = start; k < end; ++k)
      b.n = std::max(b.n, static_cast<int>(rest.strand_size(order[k])));
    b.n = std::max(b.n, 1);
    b.data.assign(static_cast<std::size_t>(kFields) * static_cast<std::size_t>(b.n) *
                      static_cast<std::size_t>(W),
                  0.0f);
    for (int l = 0; l < W; ++l) {
      const std::size_t k = start + static_cast<std::size_t>(l);
      const bool real = k < end;
      // Padding lanes copy the block's first guide and are never read back.
      const std::uint32_t g = order[real ? k : start];
      b.guide[l] = real ? static_cast<int>(g) : -1;
      const int count = static_cast<int>(rest.strand_size(g));
      b.count[l] = count;
      if (real) {
        if (count == 0) ++empty;
        if (count == 1) ++single;
        if (count > 0) {
          centroid += rest.root(g);
          ++rooted;
        }
      }
      const std::uint32_t begin = rest.offsets[g];
      Vec3 prev = Vec3::Zero();
      for (int i = 0; i < b.n; ++i) {
        const Vec3 r =
            count == 0 ? Vec3::Zero()
                       : Vec3(rest.positions
                                  .row(begin + static_cast<std::uint32_t>(std::min(i, count - 1)))
                                  .transpose());
        const int at = i * W + l;
        b.f(kRX)[at] = r.x();
        b.f(kRY)[at] = r.y();
        b.f(kRZ)[at] = r.z();
        if (i > 0) {
          const Vec3 e = r - prev;
          const float length = e.norm();
          if (length > 1e-9f) {
            b.f(kLen)[at] = length;
            b.f(kInvLen)[at] = 1.0f / length;
            b.f(kUX)[at] = e.x() / length;
            b.f(kUY)[at] = e.y() / length;
            b.f(kUZ)[at] = e.z() / length;
          } else if (real && i < count) {
            ++zero_segments;
          }
        }
        b.f(kFixed)[at] = i < std::min(pin, std::max(count, 1)) ? 1.0f : 0.0f;
        prev = r;
      }
    }
    m.blocks.push_back(std::move(b));
  }
  if (rooted) m.root_centroid = centroid / static_cast<float>(rooted);
  if (zero_segments)
    m.warnings.push_back(std::to_string(zero_segments) +
                         " zero-length guide segments: kept at zero length (the point stays on "
                         "its predecessor)");
  if (single)
    m.warnings.push_back(std::to_string(single) + " guides of one point: carried rigidly");
  if (empty) m.warnings.push_back(std::to_string(empty) + " guides without points: ignored");
  m.positions = rest.positions;
  m.previous = rest.positions;
  m.sim_ms.assign(m.blocks.size(), 0.0);
  m.col_ms.assign(m.blocks.size(), 0.0);
  m.rest_state();
}

GuideSimulator::~GuideSimulator() = default;
GuideSimulator::GuideSimulator(GuideSimulator&&) noexcept = default;
GuideSimulator& GuideSimulator::operator=(GuideSimulator&&) noexcept = default;

std::size_t GuideSimulator::guide_count() const {
  return impl_->rest.strand_count();
}
const DynamicsParams& GuideSimulator::params() const {
  return impl_->params;
}
const StrandSetData& GuideSimulator::rest() const {
  return impl_->rest;
}
const std::vector<std::string>& GuideSimulator::warnings() const {
  return impl_->warnings;
}
const anim::RigidPose& GuideSimulator::pose() const {
  return impl_->pose;
}
const anim::RigidPose& GuideSimulator::previous_pose() const {
  return impl_->previous_pose;
}
const PointMatrix& GuideSimulator::positions() const {
  return impl_->positions;
}
const PointMatrix& GuideSimulator::previous_positions() const {
  return impl_->previous;
}

PointMatrix GuideSimulator::world_positions() const {
  const Eigen::Matrix3f R = impl_->pose.matrix();
  const Vec3& t = impl_->pose.translation;
  PointMatrix out(impl_->positions.rows(), 3);
  for (Eigen::Index i = 0; i < out.rows(); ++i)
    out.row(i) = anim::transform_point(R, t, impl_->positions.row(i).transpose()).transpose();
  return out;
}

void GuideSimulator::reset(const anim::RigidPose& pose) {
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite())
    throw std::invalid_argument("GuideSimulator::reset: non-finite pose");
  Impl& m = *impl_;
  m.rest_state();
  m.pose = m.previous_pose = pose;
  m.positions = m.rest.positions;
  m.previous = m.positions;
}

void GuideSimulator::teleport(const anim::RigidPose& pose) {
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite())
    throw std::invalid_argument("GuideSimulator::teleport: non-finite pose");
  // The state is relative to the head already: only the pose changes.
  Impl& m = *impl_;
  m.pose = m.previous_pose = pose;
  m.previous = m.positions;
}

void GuideSimulator::freeze() {
  Impl& m = *impl_;
  for (Block& b : m.blocks) {
    const std::size_t n = static_cast<std::size_t>(b.n) * static_cast<std::size_t>(b.w);
    for (int f : {kWX, kWY, kWZ}) std::fill(b.f(f), b.f(f) + n, 0.0f);
  }
  m.previous = m.positions;
  m.previous_pose = m.pose;
}

bool GuideSimulator::step(const anim::RigidPose& target, double dt, StageTimes* times) {
  const anim::RigidPose to = anim::checked_step_target(target, dt, "GuideSimulator::step");
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  if (anim::is_pose_jump(m.pose, to, m.root_centroid, m.params.teleport_distance,
                         m.params.teleport_angle)) {
    teleport(to);
    if (times) times->guide_sim_ms += ms(Clock::now() - t0);
    return true;
  }
  const int S = m.params.substeps;
  const double h = dt / S;
  m.set_stiffness(h);
  Constants c;
  c.dt = static_cast<float>(h);
  c.inv_dt = static_cast<float>(1.0 / h);
  c.carry = static_cast<float>(h * std::exp(-static_cast<double>(m.params.damping) * h));
  c.ftl = m.params.ftl_damping;
  c.friction = m.params.friction;
  c.max_speed = m.params.max_speed;
  c.max_step = static_cast<float>(m.params.max_speed * h);
  c.margin = m.params.collision_margin;

  std::vector<Substep> subs(static_cast<std::size_t>(S));
  Eigen::Matrix3f R_prev = m.pose.matrix();
  Vec3 t_prev = m.pose.translation;
  for (int s = 0; s < S; ++s) {
    const float f = static_cast<float>(s + 1) / static_cast<float>(S);
    const Eigen::Quaternionf q =
        s + 1 == S ? to.rotation : m.pose.rotation.slerp(f, to.rotation).normalized();
    const Vec3 t =
        s + 1 == S ? to.translation : Vec3((1 - f) * m.pose.translation + f * to.translation);
    const Eigen::Matrix3f R = q.toRotationMatrix();
    const Eigen::Matrix3f dR = R.transpose() * R_prev;
    const Vec3 dT = R.transpose() * (t_prev - t);
    const Vec3 held = m.params.groom_holds_gravity ? m.params.gravity : Vec3::Zero();
    const Vec3 g = (R.transpose() * m.params.gravity - held) * static_cast<float>(h * h);
    Substep& sub = subs[static_cast<std::size_t>(s)];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) sub.R[3 * r + k] = dR(r, k);
    for (int k = 0; k < 3; ++k) {
      sub.T[k] = dT[k];
      sub.G[k] = g[k];
    }
    R_prev = R;
    t_prev = t;
  }

  std::swap(m.previous, m.positions);  // export_block() rewrites every row
  m.previous_pose = m.pose;
  const BodyCollider* grid = m.collider.get();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m.blocks.size(), 1), [&](const auto& r) {
    for (std::size_t bi = r.begin(); bi < r.end(); ++bi) {
      m.kernel(m.blocks[bi], subs.data(), S, c, grid, &m.sim_ms[bi], &m.col_ms[bi]);
      m.export_block(m.blocks[bi]);
    }
  });
  m.pose = to;
  if (times) {
    // The parallel pass's wall time, split between the stages by the CPU time each took.
    const double wall = ms(Clock::now() - t0);
    const double cs = std::accumulate(m.sim_ms.begin(), m.sim_ms.end(), 0.0);
    const double cc = std::accumulate(m.col_ms.begin(), m.col_ms.end(), 0.0);
    const double share = cs + cc > 0 ? cc / (cs + cc) : 0.0;
    times->collisions_ms += wall * share;
    times->guide_sim_ms += wall * (1.0 - share);
  }
  return false;
}

}  // namespace ss::dynamics
