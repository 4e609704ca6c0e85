#include "core/dynamics/inertial_training.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/dynamics/inertial_driver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

namespace ss::dynamics {

namespace {

using Vec3 = Eigen::Vector3f;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// Uniform and normal draws from the raw 64-bit stream, the same with every standard library.
struct Random {
  std::mt19937_64 engine;
  explicit Random(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(engine() % n); }
  double normal() {  // Box-Muller
    const double a = 1.0 - uniform(), b = uniform();
    return std::sqrt(-2.0 * std::log(a)) * std::cos(2.0 * M_PI * b);
  }
};

// The strands of `rest` listed in `pick`, in that order.
StrandSetData subset(const StrandSetData& rest, const std::vector<std::uint32_t>& pick) {
  StrandSetData out;
  out.offsets.assign(1, 0);
  for (std::uint32_t s : pick) out.offsets.push_back(out.offsets.back() + rest.strand_size(s));
  out.positions.resize(out.offsets.back(), 3);
  const bool normals = rest.root_normals.rows() == static_cast<Eigen::Index>(rest.strand_count());
  if (normals) out.root_normals.resize(static_cast<Eigen::Index>(pick.size()), 3);
  for (std::size_t k = 0; k < pick.size(); ++k) {
    const std::uint32_t s = pick[k];
    out.positions.middleRows(out.offsets[k], rest.strand_size(s)) =
        rest.positions.middleRows(rest.offsets[s], rest.strand_size(s));
    if (normals) out.root_normals.row(static_cast<Eigen::Index>(k)) = rest.root_normals.row(s);
  }
  return out;
}

// The points the model moves: every point past the pinned ones.
struct FreePoints {
  std::vector<std::uint32_t> row, root_row;
  std::vector<float> u;
};

FreePoints free_points(const StrandSetData& rest, const DynamicsParams& params) {
  const std::uint32_t pinned = params.pin_root_segment ? 2 : 1;
  FreePoints f;
  for (std::size_t s = 0; s < rest.strand_count(); ++s) {
    const std::uint32_t begin = rest.offsets[s], n = rest.strand_size(s);
    for (std::uint32_t k = pinned; k < n; ++k) {
      f.row.push_back(begin + k);
      f.root_row.push_back(begin);
      f.u.push_back(static_cast<float>(k) / static_cast<float>(n - 1));
    }
  }
  return f;
}

struct Adam {
  std::vector<Eigen::MatrixXf> mw, vw;
  std::vector<Eigen::VectorXf> mb, vb;
  int t = 0;
  explicit Adam(const InertialModel& m) {
    for (std::size_t l = 0; l < m.layer_count(); ++l) {
      mw.push_back(Eigen::MatrixXf::Zero(m.weights[l].rows(), m.weights[l].cols()));
      vw.push_back(mw.back());
      mb.push_back(Eigen::VectorXf::Zero(m.biases[l].size()));
      vb.push_back(mb.back());
    }
  }
  void update(InertialModel& m, const InertialGradient& g, float lr) {
    constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
    ++t;
    const float c1 = 1.0f - std::pow(b1, static_cast<float>(t));
    const float c2 = 1.0f - std::pow(b2, static_cast<float>(t));
    const float step = lr * std::sqrt(c2) / c1;
    for (std::size_t l = 0; l < m.layer_count(); ++l) {
      mw[l] = b1 * mw[l] + (1.0f - b1) * g.weights[l];
      vw[l] = b2 * vw[l] + (1.0f - b2) * g.weights[l].cwiseProduct(g.weights[l]);
      m.weights[l].array() -= step * mw[l].array() / (vw[l].array().sqrt() + eps);
      mb[l] = b1 * mb[l] + (1.0f - b1) * g.biases[l];
      vb[l] = b2 * vb[l] + (1.0f - b2) * g.biases[l].cwiseProduct(g.biases[l]);
      m.biases[l].array() -= step * mb[l].array() / (vb[l].array().sqrt() + eps);
    }
  }
};

// Training samples: a point of a frame t >= 1 of a sequence, the frames before clamped at 0.
struct Pool {
  const StrandSetData* rest = nullptr;
  const FreePoints* free = nullptr;
  const std::vector<GuideSequence>* seqs = nullptr;
  std::vector<std::vector<InertialPoseFeatures>> pose;          // [sequence][frame], frame 0 unused
  std::vector<std::pair<std::uint32_t, std::uint32_t>> frames;  // (sequence, frame)

  // Inputs into x (kInertialInputs floats), target offset change (metres) into y.
  void sample(std::size_t frame_index, std::size_t k, const Vec3& n1, const Vec3& n2, float* x,
              Vec3* y) const {
    const auto [s, t] = frames[frame_index];
    const GuideSequence& q = (*seqs)[s];
    const std::uint32_t i = free->row[k];
    const Vec3 r = rest->positions.row(i).transpose();
    const Vec3 o1 = Vec3(q.positions[t - 1].row(i).transpose()) - r + n1;
    const Vec3 o2 = Vec3(q.positions[t >= 2 ? t - 2 : 0].row(i).transpose()) - r + n2;
    inertial_point_features(pose[s][t], r, rest->positions.row(free->root_row[k]).transpose(),
                            free->u[k], o1, o2, x);
    *y = Vec3(q.positions[t].row(i).transpose()) - r - o1;
  }
};

}  // namespace

GuideSequence record_guide_sequence(const StrandSetData& rest, const DynamicsParams& params,
                                    std::shared_ptr<const BodyCollider> collider,
                                    const PoseTrackData& track, double settle_seconds) {
  if (track.frame_count() == 0)
    throw std::invalid_argument("record_guide_sequence: the track is empty");
  if (!std::isfinite(track.frames_per_second) || track.frames_per_second <= 0)
    throw std::invalid_argument("record_guide_sequence: frames_per_second must be positive");
  if (!std::isfinite(settle_seconds) || settle_seconds < 0 || settle_seconds > 60)
    throw std::invalid_argument("record_guide_sequence: settle_seconds must be in [0, 60]");
  GuideSimulator sim(rest, params, std::move(collider));
  GuideSequence seq;
  seq.frame_seconds = 1.0 / track.frames_per_second;
  const anim::RigidPose first = anim::sample_pose(track, 0);
  sim.reset(first);
  const int settle = static_cast<int>(std::ceil(settle_seconds / seq.frame_seconds - 1e-9));
  for (int f = 0; f < settle; ++f) sim.step(first, seq.frame_seconds);
  sim.freeze();
  seq.poses.push_back(sim.pose());
  seq.positions.push_back(sim.positions());
  for (std::size_t f = 1; f < track.frame_count(); ++f) {
    sim.step(anim::sample_pose(track, static_cast<double>(f)), seq.frame_seconds);
    seq.poses.push_back(sim.pose());
    seq.positions.push_back(sim.positions());
  }
  return seq;
}

std::vector<PoseTrackData> make_training_tracks(std::size_t per_preset, std::size_t frames,
                                                double fps, std::uint64_t seed) {
  if (frames == 0) throw std::invalid_argument("make_training_tracks: no frames asked for");
  if (!std::isfinite(fps) || fps <= 0)
    throw std::invalid_argument("make_training_tracks: fps must be positive");
  Random rng(seed);
  std::vector<PoseTrackData> tracks;
  const anim::MotionPreset presets[] = {anim::MotionPreset::Nod, anim::MotionPreset::Shake,
                                        anim::MotionPreset::Turn, anim::MotionPreset::Walk};
  for (std::size_t k = 0; k < per_preset; ++k)
    for (anim::MotionPreset preset : presets) {
      anim::MotionPresetParams p = anim::motion_preset_params(preset);
      p.amplitude *= static_cast<float>(0.6 + 0.8 * rng.uniform());
      p.frequency *= static_cast<float>(0.6 + 0.8 * rng.uniform());
      p.frames = frames;
      p.frames_per_second = fps;
      tracks.push_back(anim::make_motion_track(p));
    }
  return tracks;
}

InertialErrors evaluate_inertial_model(const std::shared_ptr<const InertialModel>& model,
                                       const StrandSetData& rest, const DynamicsParams& params,
                                       std::shared_ptr<const BodyCollider> collider,
                                       const std::vector<GuideSequence>& sequences) {
  InertialDriver driver(rest, model, params, std::move(collider));
  const FreePoints free = free_points(rest, params);
  InertialErrors e;
  e.points = free.row.size();
  double ls = 0, ls2 = 0, rs = 0, rs2 = 0;
  for (const GuideSequence& q : sequences) {
    if (q.frame_count() == 0) continue;
    for (const PointMatrix& p : q.positions)
      if (p.rows() != rest.positions.rows())
        throw std::invalid_argument("evaluate_inertial_model: a sequence of another layout");
    driver.reset(q.poses[0], &q.positions[0]);
    for (std::size_t t = 1; t < q.frame_count(); ++t) {
      driver.step(q.poses[t], q.frame_seconds);
      const PointMatrix& sim = q.positions[t];
      for (std::uint32_t i : free.row) {
        const double dl = (driver.positions().row(i) - sim.row(i)).norm();
        const double dr = (q.positions[0].row(i) - sim.row(i)).norm();
        ls += dl;
        ls2 += dl * dl;
        rs += dr;
        rs2 += dr * dr;
        e.learned_max_m = std::max(e.learned_max_m, dl);
        e.rigid_max_m = std::max(e.rigid_max_m, dr);
      }
      ++e.frames;
    }
  }
  const double n = static_cast<double>(e.frames) * static_cast<double>(e.points);
  if (n > 0) {
    e.learned_mean_m = ls / n;
    e.learned_rms_m = std::sqrt(ls2 / n);
    e.rigid_mean_m = rs / n;
    e.rigid_rms_m = std::sqrt(rs2 / n);
  }
  return e;
}

namespace {

// The progress callback's reports: false when the caller asks to stop.
using Tell = std::function<bool(const char*, double, double)>;

// train_inertial_model's checks, and the tracks split into training and held-out ones (the
// options' held-out tracks, else the last held_out_count of `tracks`), all at one frame rate.
void check_and_split_tracks(const StrandSetData& rest, const std::vector<PoseTrackData>& tracks,
                            const InertialTrainOptions& o, std::vector<PoseTrackData>* train,
                            std::vector<PoseTrackData>* held) {
  const std::string problem = rest.validate();
  if (!problem.empty()) throw std::invalid_argument("train_inertial_model: " + problem);
  if (rest.strand_count() == 0) throw std::invalid_argument("train_inertial_model: no guides");
  const std::string bad = check_dynamics_params(o.dynamics);
  if (!bad.empty()) throw std::invalid_argument("train_inertial_model: " + bad);
  if (o.training_guides == 0 || o.epochs < 1 || o.batches_per_epoch == 0 || o.batch_size == 0)
    throw std::invalid_argument(
        "train_inertial_model: training_guides, epochs, batches_per_epoch and batch_size must be "
        ">= 1");
  if (!(o.learning_rate > 0) || !std::isfinite(o.learning_rate))
    throw std::invalid_argument("train_inertial_model: learning_rate must be positive");
  if (!(o.input_noise_m >= 0) || !std::isfinite(o.input_noise_m))
    throw std::invalid_argument("train_inertial_model: input_noise_m must be finite and >= 0");
  *train = tracks;
  *held = o.held_out;
  if (held->empty()) {
    if (o.held_out_count == 0 || tracks.size() <= o.held_out_count)
      throw std::invalid_argument(
          "train_inertial_model: give held-out tracks, or more tracks than held_out_count");
    held->assign(train->end() - static_cast<std::ptrdiff_t>(o.held_out_count), train->end());
    train->resize(train->size() - o.held_out_count);
  }
  if (train->empty()) throw std::invalid_argument("train_inertial_model: no training tracks");
  const double fps = train->front().frames_per_second;
  for (const auto* list : {train, held})
    for (const PoseTrackData& t : *list) {
      if (t.frame_count() < 2)
        throw std::invalid_argument("train_inertial_model: every track needs two frames or more");
      if (t.frames_per_second != fps)
        throw std::invalid_argument(
            "train_inertial_model: every track must have the same frame rate");
    }
}

// The training pool over the training sequences: every frame from the second on, with its
// pose features.
void fill_pool(const std::vector<GuideSequence>& train_seq, Pool* pool) {
  for (std::uint32_t s = 0; s < train_seq.size(); ++s) {
    const GuideSequence& q = train_seq[s];
    std::vector<InertialPoseFeatures> pf(q.frame_count());
    for (std::uint32_t t = 1; t < q.frame_count(); ++t) {
      pf[t] = inertial_pose_features(q.poses[t], q.poses[t - 1], q.poses[t >= 2 ? t - 2 : 0],
                                     q.frame_seconds);
      pool->frames.emplace_back(s, t);
    }
    pool->pose.push_back(std::move(pf));
  }
}

// The model's input and output normalisation from a fixed sample of the data (no noise).
void normalise_model(const Pool& pool, std::size_t free_points, std::size_t samples, Random& rng,
                     InertialModel* model) {
  const std::size_t n = std::min<std::size_t>(20000, samples);
  Eigen::MatrixXd X(kInertialInputs, static_cast<Eigen::Index>(n));
  Eigen::MatrixXd Y(kInertialOutputs, static_cast<Eigen::Index>(n));
  Eigen::VectorXf x(kInertialInputs);
  for (std::size_t j = 0; j < n; ++j) {
    Vec3 y;
    pool.sample(rng.below(pool.frames.size()), rng.below(free_points), Vec3::Zero(), Vec3::Zero(),
                x.data(), &y);
    X.col(static_cast<Eigen::Index>(j)) = x.cast<double>();
    Y.col(static_cast<Eigen::Index>(j)) = y.cast<double>();
  }
  const Eigen::VectorXd mean = X.rowwise().mean();
  const Eigen::VectorXd spread =
      ((X.colwise() - mean).array().square().rowwise().mean()).sqrt().matrix();
  const Eigen::VectorXd out = (Y.array().square().rowwise().mean()).sqrt().matrix();
  model->input_mean = mean.cast<float>();
  // Floors keep a feature that barely varies in training (a turn about an axis no training
  // motion used) from being blown up when it does vary later.
  model->input_scale = (1.0 / spread.array().max(1e-3)).matrix().cast<float>();
  model->output_scale = out.array().max(1e-6).matrix().cast<float>();
}

// Adam on mini-batches drawn from the pool, the learning rate on a cosine schedule; the inputs
// get a random-walk noise. Reports each epoch's mean loss; stops early when told to.
void train_epochs(const Pool& pool, std::size_t free_points, const InertialTrainOptions& o,
                  Random& rng, const Tell& tell, InertialModel* model, InertialReport* report) {
  Adam adam(*model);
  InertialGradient grad;
  const Eigen::Index B = static_cast<Eigen::Index>(o.batch_size);
  Eigen::MatrixXf X(kInertialInputs, B), T(kInertialOutputs, B);
  const std::size_t steps = static_cast<std::size_t>(o.epochs) * o.batches_per_epoch;
  const float noise = o.input_noise_m;
  const float inv_out[3] = {1.0f / model->output_scale[0], 1.0f / model->output_scale[1],
                            1.0f / model->output_scale[2]};
  for (int epoch = 0; epoch < o.epochs && !report->cancelled; ++epoch) {
    double sum = 0;
    for (std::size_t b = 0; b < o.batches_per_epoch; ++b) {
      for (Eigen::Index j = 0; j < B; ++j) {
        const std::size_t f = rng.below(pool.frames.size());
        const std::size_t k = rng.below(free_points);
        Vec3 n1 = Vec3::Zero(), n2 = Vec3::Zero();
        if (noise > 0) {
          for (int c = 0; c < 3; ++c) n2[c] = static_cast<float>(noise * rng.normal());
          // The noise of t-1 continues that of t-2 (a random walk): the velocity input is
          // disturbed less than the positions.
          for (int c = 0; c < 3; ++c)
            n1[c] = n2[c] + static_cast<float>(0.5 * noise * rng.normal());
        }
        Vec3 y;
        pool.sample(f, k, n1, n2, X.col(j).data(), &y);
        for (int c = 0; c < 3; ++c) T(c, j) = y[c] * inv_out[c];
      }
      const double progress_fraction =
          static_cast<double>(report->steps) / static_cast<double>(steps);
      const float lr =
          o.learning_rate *
          static_cast<float>(0.05 + 0.95 * 0.5 * (1 + std::cos(M_PI * progress_fraction)));
      sum += inertial_loss_and_gradient(*model, X, T, &grad);
      adam.update(*model, grad, lr);
      ++report->steps;
    }
    report->final_loss = sum / static_cast<double>(o.batches_per_epoch);
    if (!tell("training", static_cast<double>(epoch + 1) / o.epochs, report->final_loss))
      report->cancelled = true;
  }
}

// Milliseconds per frame of the simulator and of the learned driver on all guides, over the
// first `frames` frames of `track`.
void time_simulator_and_driver(const StrandSetData& rest,
                               const std::shared_ptr<const InertialModel>& model,
                               const std::shared_ptr<const BodyCollider>& collider,
                               const PoseTrackData& track, std::size_t frames, double fps,
                               const InertialTrainOptions& o, InertialReport* report) {
  const double dt = 1.0 / fps;
  GuideSimulator sim(rest, o.dynamics, collider);
  InertialDriver driver(rest, model, o.dynamics, collider);
  sim.reset(anim::sample_pose(track, 0));
  driver.reset(anim::sample_pose(track, 0));
  double sim_s = 0, drv_s = 0;
  for (std::size_t f = 1; f < frames; ++f) {
    const anim::RigidPose pose = anim::sample_pose(track, static_cast<double>(f));
    auto t0 = Clock::now();
    sim.step(pose, dt);
    sim_s += seconds_since(t0);
    t0 = Clock::now();
    driver.step(pose, dt);
    drv_s += seconds_since(t0);
  }
  report->simulator_ms_per_frame = 1e3 * sim_s / static_cast<double>(frames - 1);
  report->learned_ms_per_frame = 1e3 * drv_s / static_cast<double>(frames - 1);
}

}  // namespace

InertialTrainResult train_inertial_model(
    const StrandSetData& rest, std::shared_ptr<const BodyCollider> collider,
    const std::vector<PoseTrackData>& tracks, const InertialTrainOptions& o,
    const std::function<bool(const InertialTrainProgress&)>& progress) {
  const auto start = Clock::now();
  std::vector<PoseTrackData> train, held;
  check_and_split_tracks(rest, tracks, o, &train, &held);
  const double fps = train.front().frames_per_second;

  InertialTrainResult result;
  InertialReport& report = result.report;
  const Tell tell = [&](const char* stage, double fraction, double loss) {
    if (!progress) return true;
    InertialTrainProgress p;
    p.stage = stage;
    p.fraction = fraction;
    p.loss = loss;
    return progress(p);
  };

  // The guides the data is recorded on.
  const StrandSetData guides = rest.strand_count() > o.training_guides
                                   ? subset(rest, select_guides(rest, o.training_guides))
                                   : rest;
  const FreePoints free = free_points(guides, o.dynamics);
  if (free.row.empty())
    throw std::invalid_argument(
        "train_inertial_model: the guides have no free points (all pinned to the scalp)");
  std::vector<GuideSequence> train_seq, held_seq;
  const std::size_t total = train.size() + held.size();
  for (std::size_t k = 0; k < total; ++k) {
    const bool is_train = k < train.size();
    const PoseTrackData& t = is_train ? train[k] : held[k - train.size()];
    (is_train ? train_seq : held_seq)
        .push_back(record_guide_sequence(guides, o.dynamics, collider, t, o.settle_seconds));
    if (!tell("recording", static_cast<double>(k + 1) / static_cast<double>(total), 0)) {
      report.cancelled = true;
      result.model = make_inertial_model(o.hidden, o.seed);
      return result;
    }
  }

  Pool pool;
  pool.rest = &guides;
  pool.free = &free;
  pool.seqs = &train_seq;
  fill_pool(train_seq, &pool);
  report.training_samples = pool.frames.size() * free.row.size();

  InertialModel& model = result.model;
  model = make_inertial_model(o.hidden, o.seed);
  model.frame_seconds = 1.0 / fps;
  Random rng(o.seed ^ 0x9e3779b97f4a7c15ull);
  normalise_model(pool, free.row.size(), report.training_samples, rng, &model);
  train_epochs(pool, free.row.size(), o, rng, tell, &model, &report);
  const std::string bad_model = model.validate();
  if (!bad_model.empty())
    throw std::runtime_error("train_inertial_model: training diverged (" + bad_model +
                             "); lower the learning rate");
  if (report.cancelled) {
    report.training_seconds = seconds_since(start);
    return result;
  }

  // Held-out error, then speed on all guides.
  const auto shared = std::make_shared<const InertialModel>(model);
  report.held_out = evaluate_inertial_model(shared, guides, o.dynamics, collider, held_seq);
  if (!tell("evaluating", 0.5, report.final_loss)) report.cancelled = true;
  const std::size_t frames = std::min(o.timing_frames, held.front().frame_count());
  if (frames > 1 && !report.cancelled)
    time_simulator_and_driver(rest, shared, collider, held.front(), frames, fps, o, &report);
  tell("evaluating", 1.0, report.final_loss);
  report.training_seconds = seconds_since(start);
  return result;
}

}  // namespace ss::dynamics
