#include "core/dynamics/inertial_driver.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Vec3 = Eigen::Vector3f;
using Clock = std::chrono::steady_clock;

// Columns per model evaluation: fixed, so the grouping of every product is the same for any
// thread count.
constexpr std::size_t kChunk = 1024;

}  // namespace

struct InertialDriver::Impl {
  std::shared_ptr<const InertialModel> model;
  std::shared_ptr<const BodyCollider> collider;
  DynamicsParams params;
  StrandSetData rest;
  // Per free point (one model column each): its row, its strand's root row, its index parameter.
  std::vector<std::uint32_t> row, root_row;
  std::vector<float> u;
  std::vector<float> length;  // per row: rest length of the segment ending there (0 at roots)
  int pinned = 2;             // leading points per strand that follow the head rigidly
  PointMatrix positions, previous, next;
  anim::RigidPose pose, previous_pose;
  Vec3 root_centroid = Vec3::Zero();

  // Roots (and the pinned segment) on the scalp, every segment back to its rest length, then
  // points inside the body pushed out and the lengths restored after each push.
  void project(std::size_t s) {
    const std::uint32_t begin = rest.offsets[s], end = rest.offsets[s + 1];
    const std::uint32_t fixed_end = std::min<std::uint32_t>(end, begin + pinned);
    for (std::uint32_t i = begin; i < fixed_end; ++i) next.row(i) = rest.positions.row(i);
    const BodyCollider* body = collider.get();
    const float margin = params.collision_margin;
    for (std::uint32_t i = std::max(fixed_end, begin + 1); i < end; ++i) {
      const Vec3 p = next.row(i - 1).transpose();
      Vec3 q = next.row(i).transpose();
      const float L = length[i];
      const auto restore = [&] {
        const Vec3 e = q - p;
        const float n = e.norm();
        q = n > 1e-12f ? Vec3(p + e * (L / n)) : Vec3(p);
      };
      restore();
      if (body)
        for (int round = 0; round < 3; ++round) {
          float d, gx, gy, gz;
          if (!may_touch(*body, q.x(), q.y(), q.z(), margin) ||
              !sample_distance(body->distance, q.x(), q.y(), q.z(), &d, &gx, &gy, &gz) ||
              d >= margin)
            break;
          const Vec3 g(gx, gy, gz);
          const float gn = g.norm();
          if (!(gn > 1e-12f)) break;
          q += ((margin - d) / gn) * g;
          restore();
        }
      next.row(i) = q.transpose();
    }
  }
};

InertialDriver::InertialDriver(const StrandSetData& rest,
                               std::shared_ptr<const InertialModel> model,
                               const DynamicsParams& params,
                               std::shared_ptr<const BodyCollider> collider)
    : impl_(std::make_unique<Impl>()) {
  const std::string problem = rest.validate();
  if (!problem.empty()) throw std::invalid_argument("InertialDriver: " + problem);
  if (rest.strand_count() == 0) throw std::invalid_argument("InertialDriver: no guides");
  if (!model) throw std::invalid_argument("InertialDriver: no model");
  const std::string bad_model = model->validate();
  if (!bad_model.empty()) throw std::invalid_argument("InertialDriver: " + bad_model);
  const std::string bad = check_dynamics_params(params);
  if (!bad.empty()) throw std::invalid_argument("InertialDriver: " + bad);
  Impl& m = *impl_;
  m.model = std::move(model);
  m.collider = collider && !collider->empty() ? std::move(collider) : nullptr;
  m.params = params;
  m.rest = rest;
  m.pinned = params.pin_root_segment ? 2 : 1;
  m.length.assign(rest.point_count(), 0.0f);
  std::size_t rooted = 0;
  for (std::size_t s = 0; s < rest.strand_count(); ++s) {
    const std::uint32_t begin = rest.offsets[s], n = rest.strand_size(s);
    if (n == 0) continue;
    m.root_centroid += rest.root(s);
    ++rooted;
    for (std::uint32_t k = 1; k < n; ++k)
      m.length[begin + k] =
          (rest.positions.row(begin + k) - rest.positions.row(begin + k - 1)).norm();
    for (std::uint32_t k = static_cast<std::uint32_t>(m.pinned); k < n; ++k) {
      m.row.push_back(begin + k);
      m.root_row.push_back(begin);
      m.u.push_back(static_cast<float>(k) / static_cast<float>(n - 1));
    }
  }
  if (rooted) m.root_centroid /= static_cast<float>(rooted);
  m.next = rest.positions;
  reset({});
}

InertialDriver::~InertialDriver() = default;
InertialDriver::InertialDriver(InertialDriver&&) noexcept = default;
InertialDriver& InertialDriver::operator=(InertialDriver&&) noexcept = default;

std::size_t InertialDriver::guide_count() const {
  return impl_->rest.strand_count();
}
const StrandSetData& InertialDriver::rest() const {
  return impl_->rest;
}
const InertialModel& InertialDriver::model() const {
  return *impl_->model;
}
const anim::RigidPose& InertialDriver::pose() const {
  return impl_->pose;
}
const anim::RigidPose& InertialDriver::previous_pose() const {
  return impl_->previous_pose;
}
const PointMatrix& InertialDriver::positions() const {
  return impl_->positions;
}
const PointMatrix& InertialDriver::previous_positions() const {
  return impl_->previous;
}

void InertialDriver::reset(const anim::RigidPose& pose, const PointMatrix* start) {
  if (!pose.rotation.coeffs().allFinite() || !pose.translation.allFinite() ||
      !(pose.rotation.norm() > 0))
    throw std::invalid_argument("InertialDriver::reset: non-finite pose");
  Impl& m = *impl_;
  if (start && start->rows() != m.rest.positions.rows())
    throw std::invalid_argument("InertialDriver::reset: " + std::to_string(start->rows()) +
                                " points for guides of " + std::to_string(m.rest.positions.rows()));
  if (start && !start->allFinite())
    throw std::invalid_argument("InertialDriver::reset: non-finite start positions");
  m.pose = pose;
  m.pose.rotation.normalize();
  m.previous_pose = m.pose;
  m.positions = start ? *start : m.rest.positions;
  m.previous = m.positions;
}

bool InertialDriver::step(const anim::RigidPose& target, double dt, StageTimes* times) {
  const anim::RigidPose to = anim::checked_step_target(target, dt, "InertialDriver::step");
  Impl& m = *impl_;
  const auto t0 = Clock::now();
  if (anim::is_pose_jump(m.pose, to, m.root_centroid, m.params.teleport_distance,
                         m.params.teleport_angle)) {
    m.pose = m.previous_pose = to;
    m.previous = m.positions;
    if (times)
      times->guide_sim_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return true;
  }
  const InertialPoseFeatures pf = inertial_pose_features(to, m.pose, m.previous_pose, dt);
  const InertialModel& model = *m.model;
  const std::size_t M = m.row.size();
  const std::size_t chunks = (M + kChunk - 1) / kChunk;
  const PointMatrix& P = m.rest.positions;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks, 1), [&](const auto& r) {
    Eigen::MatrixXf X(kInertialInputs, static_cast<Eigen::Index>(kChunk)), Y;
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      const std::size_t a = c * kChunk, b = std::min(M, a + kChunk);
      const Eigen::Index n = static_cast<Eigen::Index>(b - a);
      for (std::size_t k = a; k < b; ++k) {
        const std::uint32_t i = m.row[k];
        const Vec3 rest = P.row(i).transpose();
        const Vec3 o1 = Vec3(m.positions.row(i).transpose()) - rest;
        const Vec3 o2 = Vec3(m.previous.row(i).transpose()) - rest;
        inertial_point_features(pf, rest, P.row(m.root_row[k]).transpose(), m.u[k], o1, o2,
                                X.col(static_cast<Eigen::Index>(k - a)).data());
      }
      inertial_forward(model, X.leftCols(n), &Y);
      for (Eigen::Index j = 0; j < n; ++j) {
        const std::uint32_t i = m.row[a + static_cast<std::size_t>(j)];
        m.next.row(i) = m.positions.row(i) + Y.col(j).cwiseProduct(model.output_scale).transpose();
      }
    }
  });
  const std::size_t S = m.rest.strand_count();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, S, 16), [&](const auto& r) {
    for (std::size_t s = r.begin(); s < r.end(); ++s) m.project(s);
  });
  std::swap(m.previous, m.positions);
  std::swap(m.positions, m.next);
  m.previous_pose = m.pose;
  m.pose = to;
  if (times)
    times->guide_sim_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return false;
}

}  // namespace ss::dynamics
