// Tests of the learned inertial model: the MLP's gradient against central finite differences, the
// weight file's round trip and its refusal of truncated, oversized, NaN and foreign files, a small
// training run whose held-out rollout beats rigid hair against the simulator and is the same on
// a second run, and the learned and rigid drivers keeping roots on the scalp and segment lengths.
#include "core/dynamics/hair_animation.hpp"
#include "core/dynamics/inertial_driver.hpp"
#include "core/dynamics/inertial_model.hpp"
#include "core/dynamics/inertial_training.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/io/file_error.hpp"
#include "core/synthetic/hairstyle.hpp"
#include "core/synthetic/head_mesh.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <stdexcept>

namespace ss::dynamics {
namespace {

struct Demo {
  StrandSetData hair, guides;
  std::shared_ptr<const BodyCollider> collider;
  Demo() {
    const MeshData head = synthetic::make_head_bust();
    synthetic::HairParams p = synthetic::hair_params(synthetic::HairPreset::Wavy);
    p.strands = 400;
    p.points_per_strand = 16;
    hair = synthetic::grow_hairstyle(head, p);
    Eigen::Vector3f lo, hi;
    strand_reach_box(hair, &lo, &hi);
    collider = std::make_shared<BodyCollider>(collider_from_shape(synthetic::HeadShape(), lo, hi));
    HairAnimationOptions o;
    o.guide_count = 24;
    o.settle_seconds = 0;
    guides = HairAnimation(hair, collider, o).follower().guide_rest();
  }
};

const Demo& demo() {
  static const Demo d;
  return d;
}

Eigen::MatrixXf random_matrix(int rows, int cols, std::mt19937& rng, float scale) {
  std::uniform_real_distribution<float> u(-scale, scale);
  Eigen::MatrixXf m(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) m(r, c) = u(rng);
  return m;
}

TEST(InertialModel, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(3);
  InertialModel m = make_inertial_model({6, 5}, 7);
  // Non-trivial normalisation and biases, so every term of the chain rule is exercised.
  m.input_mean = random_matrix(kInertialInputs, 1, rng, 0.3f);
  m.input_scale = (random_matrix(kInertialInputs, 1, rng, 0.5f).array() + 1.0f).matrix();
  for (auto& b : m.biases) b = random_matrix(static_cast<int>(b.size()), 1, rng, 0.2f);
  const Eigen::MatrixXf X = random_matrix(kInertialInputs, 9, rng, 1.0f);
  const Eigen::MatrixXf T = random_matrix(kInertialOutputs, 9, rng, 1.0f);
  InertialGradient g;
  inertial_loss_and_gradient(m, X, T, &g);
  ASSERT_EQ(g.weights.size(), 3u);
  InertialGradient scratch;
  const float h = 1e-2f;
  int checked = 0;
  double worst = 0;
  for (std::size_t l = 0; l < m.layer_count(); ++l) {
    const auto probe = [&](float* value, float analytic) {
      const float keep = *value;
      *value = keep + h;
      const double up = inertial_loss_and_gradient(m, X, T, &scratch);
      *value = keep - h;
      const double down = inertial_loss_and_gradient(m, X, T, &scratch);
      *value = keep;
      const double fd = (up - down) / (2.0 * h);
      const double err = std::abs(fd - analytic) / std::max(1e-2, std::abs(fd));
      worst = std::max(worst, err);
      EXPECT_NEAR(fd, analytic, 2e-3 + 1e-2 * std::abs(fd)) << "layer " << l;
      ++checked;
    };
    for (Eigen::Index k = 0; k < m.weights[l].size(); ++k)
      probe(m.weights[l].data() + k, g.weights[l].data()[k]);
    for (Eigen::Index k = 0; k < m.biases[l].size(); ++k)
      probe(m.biases[l].data() + k, g.biases[l][k]);
  }
  EXPECT_EQ(checked, static_cast<int>(m.parameter_count()));
  EXPECT_LT(worst, 2e-2);
  // The loss itself: half the mean squared error of the forward pass.
  Eigen::MatrixXf Y;
  inertial_forward(m, X, &Y);
  EXPECT_NEAR(inertial_loss_and_gradient(m, X, T, &scratch), 0.5 * (Y - T).squaredNorm() / 9.0,
              1e-5);
}

TEST(InertialModel, SaveLoadRoundTripAndBadFiles) {
  const auto dir = test::output_dir("inertial_model");
  InertialModel m = make_inertial_model({8, 4}, 5);
  m.input_mean.setLinSpaced(kInertialInputs, -1, 1);
  m.input_scale.setLinSpaced(kInertialInputs, 0.5f, 2);
  m.output_scale << 1e-3f, 2e-3f, 3e-3f;
  m.frame_seconds = 1.0 / 24.0;
  const auto path = dir / "model.ssinertial";
  save_inertial_model(path, m);
  const InertialModel r = load_inertial_model(path);
  ASSERT_EQ(r.widths, m.widths);
  for (std::size_t l = 0; l < m.layer_count(); ++l) {
    EXPECT_EQ(r.weights[l], m.weights[l]);
    EXPECT_EQ(r.biases[l], m.biases[l]);
  }
  EXPECT_EQ(r.input_mean, m.input_mean);
  EXPECT_EQ(r.input_scale, m.input_scale);
  EXPECT_EQ(r.output_scale, m.output_scale);
  EXPECT_EQ(r.frame_seconds, m.frame_seconds);

  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(bytes.size(), 8 + 4 + 4 + 4 * 4 + 8 + 4 * (28 + 28 + 3) + 4 * (29 * 8 + 9 * 4 + 5 * 3));
  const auto expect_error = [&](const std::string& content, const std::string& name,
                                const std::string& words) {
    const auto bad = dir / name;
    std::ofstream(bad, std::ios::binary) << content;
    try {
      load_inertial_model(bad);
      ADD_FAILURE() << name << " was accepted";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error(bytes.substr(0, bytes.size() - 7), "truncated.ssinertial", "bytes, its header says");
  expect_error(bytes + "xx", "longer.ssinertial", "bytes, its header says");
  expect_error(bytes.substr(0, 13), "header.ssinertial", "truncated");
  expect_error("GLTFjunkjunkjunk", "foreign.ssinertial", "no SSINERT1 magic");
  std::string nan = bytes;
  const float q = std::nanf("");
  const std::size_t at = bytes.size() - 4 * 5;  // inside the last layer's weights
  std::memcpy(nan.data() + at, &q, 4);
  expect_error(nan, "nan.ssinertial", "@" + std::to_string(at) + ": non-finite value");
  std::string wide = bytes;
  const std::uint32_t w = 27;  // the input width
  std::memcpy(wide.data() + 16, &w, 4);
  expect_error(wide, "inputs.ssinertial", "not 28 to 3");
  EXPECT_THROW(load_inertial_model(dir / "missing.ssinertial"), FileError);
  // An invalid model is not written.
  InertialModel broken = m;
  broken.weights[1](0, 0) = std::nanf("");
  EXPECT_THROW(save_inertial_model(dir / "broken.ssinertial", broken), FileError);
}

InertialTrainOptions small_options() {
  InertialTrainOptions o;
  o.hidden = {32, 32};
  o.epochs = 40;
  o.batches_per_epoch = 100;
  o.batch_size = 128;
  o.training_guides = 24;
  o.timing_frames = 10;
  o.seed = 4;
  return o;
}

TEST(InertialModel, LearnedModelBeatsRigidHairOnHeldOutMotionAndIsDeterministic) {
  const Demo& d = demo();
  std::vector<PoseTrackData> tracks = make_training_tracks(2, 60, 30.0, 11);
  InertialTrainOptions o = small_options();
  o.held_out = make_training_tracks(1, 60, 30.0, 12);  // other amplitudes and frequencies
  std::vector<std::string> stages;
  const InertialTrainResult a =
      train_inertial_model(d.guides, d.collider, tracks, o, [&](const InertialTrainProgress& p) {
        if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
        return true;
      });
  EXPECT_EQ((std::vector<std::string>{"recording", "training", "evaluating"}), stages);
  const InertialErrors& e = a.report.held_out;
  EXPECT_EQ(e.frames, 4u * 59u);
  EXPECT_GT(e.points, 0u);
  EXPECT_GT(e.rigid_mean_m, 1e-3);  // the held-out motion does move the hair
  EXPECT_LT(e.learned_mean_m, 0.6 * e.rigid_mean_m)
      << "learned " << e.learned_mean_m << " m, rigid " << e.rigid_mean_m << " m";
  EXPECT_LT(e.learned_rms_m, 0.7 * e.rigid_rms_m);
  EXPECT_GT(a.report.learned_ms_per_frame, 0);
  EXPECT_GT(a.report.simulator_ms_per_frame, 0);
  EXPECT_FALSE(a.report.cancelled);
  EXPECT_EQ(a.report.steps, 4000u);

  const InertialTrainResult b = train_inertial_model(d.guides, d.collider, tracks, o);
  for (std::size_t l = 0; l < a.model.layer_count(); ++l)
    EXPECT_EQ(a.model.weights[l], b.model.weights[l]) << "layer " << l;
  EXPECT_EQ(a.report.held_out.learned_mean_m, b.report.held_out.learned_mean_m);
  EXPECT_EQ(a.report.final_loss, b.report.final_loss);
}

TEST(InertialModel, CancelStopsTraining) {
  const Demo& d = demo();
  InertialTrainOptions o = small_options();
  int calls = 0;
  const InertialTrainResult r =
      train_inertial_model(d.guides, d.collider, make_training_tracks(1, 20, 30.0, 1), o,
                           [&](const InertialTrainProgress& p) {
                             ++calls;
                             return p.stage != "training";
                           });
  EXPECT_TRUE(r.report.cancelled);
  EXPECT_EQ(r.report.steps, 100u);  // one epoch
  EXPECT_TRUE(r.model.validate().empty());
}

TEST(InertialModel, DriversKeepRootsAndLengthsAndAreThreadIndependent) {
  const Demo& d = demo();
  InertialTrainOptions o = small_options();
  o.epochs = 2;
  o.timing_frames = 0;
  const auto model = std::make_shared<const InertialModel>(
      train_inertial_model(d.guides, d.collider, make_training_tracks(1, 30, 30.0, 2), o).model);
  anim::MotionPresetParams p = anim::motion_preset_params(anim::MotionPreset::Shake);
  p.frames = 40;
  const PoseTrackData shake = anim::make_motion_track(p);
  for (GuideDriver driver : {GuideDriver::Learned, GuideDriver::Rigid}) {
    SCOPED_TRACE(guide_driver_name(driver));
    HairAnimationOptions ho;
    ho.guide_count = 24;
    ho.driver = driver;
    ho.model = model;
    ho.follow.collide = true;
    std::vector<PointMatrix> runs;
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
      HairAnimation anim(d.hair, d.collider, ho);
      FrameMeasures all;
      animate_track(anim, shake, p.frames,
                    [&](std::size_t, const HairAnimation& a) { all.merge(a.measure()); });
      EXPECT_EQ(all.max_root_error_m, 0.0);
      EXPECT_LT(all.max_segment_length_error, 1e-3);
      EXPECT_LT(all.max_penetration_m, 3e-3);
      runs.push_back(anim.strands().positions);
    }
    EXPECT_EQ(runs[0], runs[1]);
  }
  // The learned driver moves the hair, relative to the head, unlike the rigid one.
  InertialDriver learned(d.guides, model, {}, d.collider);
  learned.reset({});
  for (std::size_t f = 1; f < p.frames; ++f)
    learned.step(anim::sample_pose(shake, static_cast<double>(f)), 1.0 / 30.0);
  EXPECT_GT((learned.positions() - d.guides.positions).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(InertialModel, BadInput) {
  const Demo& d = demo();
  EXPECT_THROW(make_inertial_model({0}, 1), std::invalid_argument);
  EXPECT_THROW(InertialDriver(d.guides, nullptr), std::invalid_argument);
  InertialModel m = make_inertial_model({4}, 1);
  m.output_scale[0] = 0;
  EXPECT_THROW(InertialDriver(d.guides, std::make_shared<const InertialModel>(m)),
               std::invalid_argument);
  HairAnimationOptions ho;
  ho.guide_count = 8;
  ho.driver = GuideDriver::Learned;
  EXPECT_THROW(HairAnimation(d.hair, d.collider, ho), std::invalid_argument);
  Eigen::MatrixXf wrong(5, 3);
  Eigen::MatrixXf out;
  EXPECT_THROW(inertial_forward(make_inertial_model({4}, 1), wrong, &out), std::invalid_argument);
  InertialTrainOptions o = small_options();
  EXPECT_THROW(train_inertial_model(d.guides, d.collider, make_training_tracks(1, 1, 30.0, 1), o),
               std::invalid_argument);  // one-frame tracks
  o.learning_rate = std::nanf("");
  EXPECT_THROW(train_inertial_model(d.guides, d.collider, make_training_tracks(1, 10, 30.0, 1), o),
               std::invalid_argument);
  GuideDriver g;
  EXPECT_FALSE(parse_guide_driver("physics", &g));
  EXPECT_TRUE(parse_guide_driver("learned", &g));
  EXPECT_EQ(g, GuideDriver::Learned);
}

}  // namespace
}  // namespace ss::dynamics
