#include "core/dynamics/hair_animation.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Clock = std::chrono::steady_clock;

double ms(Clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

std::vector<std::uint32_t> guides_for(const StrandSetData& rest, const HairAnimationOptions& o) {
  const std::string problem = rest.validate();
  if (!problem.empty()) throw std::invalid_argument("HairAnimation: " + problem);
  if (rest.strand_count() == 0) throw std::invalid_argument("HairAnimation: no strands");
  if (o.guide_count == 0) throw std::invalid_argument("HairAnimation: guide_count must be >= 1");
  if (!std::isfinite(o.settle_seconds) || o.settle_seconds < 0 || o.settle_seconds > 60)
    throw std::invalid_argument("HairAnimation: settle_seconds must be in [0, 60]");
  std::vector<std::uint32_t> g = select_guides(rest, o.guide_count);
  if (g.empty())
    throw std::invalid_argument("HairAnimation: no strand has two points, nothing to simulate");
  return g;
}

std::shared_ptr<const InertialModel> model_for(const HairAnimationOptions& o) {
  if (o.driver != GuideDriver::Learned) return nullptr;
  if (!o.model) throw std::invalid_argument("HairAnimation: the learned driver needs a model");
  const std::string problem = o.model->validate();
  if (!problem.empty()) throw std::invalid_argument("HairAnimation: model: " + problem);
  return o.model;
}

}  // namespace

const char* guide_driver_name(GuideDriver driver) {
  switch (driver) {
    case GuideDriver::Simulate:
      return "simulate";
    case GuideDriver::Learned:
      return "learned";
    case GuideDriver::Rigid:
      return "rigid";
  }
  return "simulate";
}

bool parse_guide_driver(const std::string& name, GuideDriver* driver) {
  for (GuideDriver d : {GuideDriver::Simulate, GuideDriver::Learned, GuideDriver::Rigid})
    if (name == guide_driver_name(d)) {
      *driver = d;
      return true;
    }
  return false;
}

FrameMeasures& FrameMeasures::merge(const FrameMeasures& o) {
  max_segment_length_error = std::max(max_segment_length_error, o.max_segment_length_error);
  max_root_error_m = std::max(max_root_error_m, o.max_root_error_m);
  max_penetration_m = std::max(max_penetration_m, o.max_penetration_m);
  penetrating_points += o.penetrating_points;
  return *this;
}

FrameMeasures measure_frame(const StrandSetData& world, const StrandSetData& rest,
                            const anim::RigidPose& pose, const BodyCollider* collider) {
  if (world.offsets != rest.offsets || world.positions.rows() != rest.positions.rows())
    throw std::invalid_argument("measure_frame: the frame and the rest groom differ in layout");
  const Eigen::Matrix3f R = pose.matrix();
  const Eigen::Matrix3f Rt = R.transpose();
  const Eigen::Vector3f t = pose.translation;
  const bool field = collider && !collider->empty();
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, rest.strand_count(), 256), FrameMeasures{},
      [&](const auto& r, FrameMeasures acc) {
        for (std::size_t s = r.begin(); s < r.end(); ++s) {
          const std::uint32_t begin = rest.offsets[s], end = rest.offsets[s + 1];
          if (begin == end) continue;
          const Eigen::Vector3f root = world.positions.row(begin).transpose();
          acc.max_root_error_m = std::max(
              acc.max_root_error_m,
              static_cast<double>((root - anim::transform_point(R, t, rest.root(s))).norm()));
          for (std::uint32_t i = begin + 1; i < end; ++i) {
            const double l0 = (rest.positions.row(i) - rest.positions.row(i - 1)).norm();
            const Eigen::Vector3f p = world.positions.row(i).transpose();
            if (l0 > 1e-9) {
              const double l = (p - Eigen::Vector3f(world.positions.row(i - 1).transpose())).norm();
              acc.max_segment_length_error =
                  std::max(acc.max_segment_length_error, std::abs(l - l0) / l0);
            }
            if (field) {
              const float d = collider->signed_distance(Rt * (p - t));
              if (d < 0) {
                ++acc.penetrating_points;
                acc.max_penetration_m = std::max(acc.max_penetration_m, static_cast<double>(-d));
              }
            }
          }
        }
        return acc;
      },
      [](FrameMeasures a, const FrameMeasures& b) { return a.merge(b); });
}

HairAnimation::HairAnimation(const StrandSetData& rest,
                             std::shared_ptr<const BodyCollider> collider,
                             const HairAnimationOptions& options)
    : rest_(rest),
      collider_(collider && !collider->empty() ? std::move(collider) : nullptr),
      options_(options),
      follower_(rest_, guides_for(rest_, options_), options_.follow, collider_),
      sim_(follower_.guide_rest(), options_.dynamics, collider_) {
  if (auto model = model_for(options_))
    learned_ = std::make_unique<InertialDriver>(follower_.guide_rest(), std::move(model),
                                                options_.dynamics, collider_);
  reset({});
}

const anim::RigidPose& HairAnimation::pose() const {
  return learned_ ? learned_->pose() : sim_.pose();
}

const PointMatrix& HairAnimation::guide_positions() const {
  return learned_ ? learned_->positions() : sim_.positions();
}

std::vector<std::string> HairAnimation::warnings() const {
  std::vector<std::string> w = sim_.warnings();
  w.insert(w.end(), follower_.warnings().begin(), follower_.warnings().end());
  return w;
}

void HairAnimation::follow(StageTimes& times) {
  const auto a = Clock::now();
  follower_.set_pose(pose());
  const auto b = Clock::now();
  follower_.update_guides(guide_positions());
  follower_.interpolate(frame_);
  const auto c = Clock::now();
  times.root_transform_ms += ms(b - a);
  times.follow_ms += ms(c - b);
}

void HairAnimation::reset(const anim::RigidPose& pose, double frame_seconds) {
  if (!std::isfinite(frame_seconds) || frame_seconds <= 0)
    throw std::invalid_argument("HairAnimation::reset: frame_seconds must be positive");
  sim_.reset(pose);
  const int settle = static_cast<int>(std::ceil(options_.settle_seconds / frame_seconds - 1e-9));
  for (int f = 0; f < settle; ++f) sim_.step(pose, frame_seconds);
  // The settled state is the start: nothing moved before it.
  sim_.freeze();
  if (learned_) learned_->reset(pose, &sim_.positions());
  times_ = StageTimes{};
  follow(times_);
}

bool HairAnimation::step(const anim::RigidPose& pose, double dt) {
  times_ = StageTimes{};
  bool teleported = false;
  switch (options_.driver) {
    case GuideDriver::Simulate:
      teleported = sim_.step(pose, dt, &times_);
      break;
    case GuideDriver::Learned:
      teleported = learned_->step(pose, dt, &times_);
      break;
    case GuideDriver::Rigid: {
      if (!std::isfinite(dt) || dt <= 0)
        throw std::invalid_argument("HairAnimation::step: dt must be finite and positive");
      // The settled shape carried by the head: no dynamics.
      const auto t0 = Clock::now();
      sim_.teleport(pose);
      times_.guide_sim_ms += ms(Clock::now() - t0);
      break;
    }
  }
  follow(times_);
  return teleported;
}

void animate_track(HairAnimation& animation, const PoseTrackData& track, std::size_t frames,
                   const std::function<void(std::size_t, const HairAnimation&)>& sink) {
  if (track.frame_count() == 0) throw std::invalid_argument("animate_track: the track is empty");
  if (frames == 0) throw std::invalid_argument("animate_track: no frames asked for");
  if (!std::isfinite(track.frames_per_second) || track.frames_per_second <= 0)
    throw std::invalid_argument("animate_track: frames_per_second must be positive");
  const double dt = 1.0 / track.frames_per_second;
  animation.reset(anim::sample_pose(track, 0), dt);
  if (sink) sink(0, animation);
  for (std::size_t f = 1; f < frames; ++f) {
    animation.step(anim::sample_pose(track, static_cast<double>(f)), dt);
    if (sink) sink(f, animation);
  }
}

}  // namespace ss::dynamics
