#pragma once
// The learned inertial model of HADES (eq. 6): a small MLP that maps, per guide point i, its rest
// position, its two previous deformed positions, its index along the strand and the scalp pose at
// t, t-1 and t-2 to the point's position at t. Float, CPU, Eigen.
//
// Everything is expressed in the head frame of time t (the frame of the rest groom, which the
// pose track moves: world = R head + t), so the model is invariant to where the head is in the
// world. Inputs per point (kInertialInputs = 28, in this order):
//    0-2   P_i, the rest position (head coordinates, metres)
//    3-5   P_i - P_0, the rest position relative to the strand's root
//    6     i / (N - 1), the normalised index
//    7-9   o1 = P'_{t-1} - P_i, the offset of the previous frame
//   10-12  o1 - o2 with o2 = P'_{t-2} - P_i: the offset's change over the previous frame
//   13-15  axis-angle of R_t^T R_{t-1} (radians): the head's turn from t-1 to t, in head axes
//   16-18  axis-angle of R_t^T R_{t-2}
//   19-21  root velocity, R_t^T (w_t - w_{t-1}) / dt, w the root's world position (m/s)
//   22-24  root acceleration, R_t^T (w_t - 2 w_{t-1} + w_{t-2}) / dt^2 (m/s^2)
//   25-27  R_t^T d - d with d = (0, -1, 0): how far gravity's direction turned in the head frame
// Output (3): the offset's change o_t - o1 in units of output_scale, so P'_t = P_i + o1 +
// output_scale .* y. Roots are not offset (they sit on the scalp).
//
// The MLP: inputs normalised ((x - input_mean) .* input_scale), hidden layers with tanh, a
// linear output layer.
#include "core/anim/rigid_pose.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace ss::dynamics {

inline constexpr int kInertialInputs = 28;
inline constexpr int kInertialOutputs = 3;

struct InertialModel {
  // Layer widths, input first: {kInertialInputs, hidden..., kInertialOutputs}.
  std::vector<int> widths;
  std::vector<Eigen::MatrixXf> weights;  // layer l: widths[l + 1] x widths[l]
  std::vector<Eigen::VectorXf> biases;   // layer l: widths[l + 1]
  Eigen::VectorXf input_mean = Eigen::VectorXf::Zero(kInertialInputs);
  Eigen::VectorXf input_scale = Eigen::VectorXf::Ones(kInertialInputs);    // 1 / spread
  Eigen::VectorXf output_scale = Eigen::VectorXf::Ones(kInertialOutputs);  // metres
  double frame_seconds = 1.0 / 30.0;  // frame time of the sequences it was trained on

  std::size_t layer_count() const { return weights.size(); }
  std::size_t parameter_count() const;
  // Empty string when widths, matrices and normalisation agree in size and every value is
  // finite (scales positive); otherwise what is wrong.
  std::string validate() const;
};

// Same shapes as the model's layers.
struct InertialGradient {
  std::vector<Eigen::MatrixXf> weights;
  std::vector<Eigen::VectorXf> biases;
};

// A model with the given hidden widths (each in [1, 4096], at most 14 of them), weights drawn
// from a Xavier-uniform distribution by a generator seeded with `seed` (deterministic), biases
// zero, identity normalisation. Throws std::invalid_argument for bad widths.
InertialModel make_inertial_model(const std::vector<int>& hidden, std::uint64_t seed);

// Outputs (kInertialOutputs x B, normalised units) of the raw inputs (kInertialInputs x B, one
// column per point). Throws std::invalid_argument for a matrix with the wrong number of rows.
void inertial_forward(const InertialModel& model, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                      Eigen::MatrixXf* outputs);

// Mean squared error over the batch, 0.5 * mean_b |y_b - target_b|^2 (normalised output units),
// and its gradient with respect to every weight and bias in *gradient (resized to the model).
// Throws std::invalid_argument when the matrices disagree in size.
double inertial_loss_and_gradient(const InertialModel& model, const Eigen::MatrixXf& inputs,
                                  const Eigen::MatrixXf& targets, InertialGradient* gradient);

// One column of inputs (see the layout above) of point i of a strand of n points, from its
// rest position and root, its previous two offsets and the frame's pose quantities. The pose
// quantities are the same for every point of a frame (rotations, gravity) or of a strand (root
// velocity, acceleration); compute them with inertial_pose_features.
struct InertialPoseFeatures {
  Eigen::Vector3f turn1 = Eigen::Vector3f::Zero();         // axis-angle of R_t^T R_{t-1}
  Eigen::Vector3f turn2 = Eigen::Vector3f::Zero();         // axis-angle of R_t^T R_{t-2}
  Eigen::Vector3f gravity_turn = Eigen::Vector3f::Zero();  // R_t^T d - d
  Eigen::Vector3f dT1 = Eigen::Vector3f::Zero();           // R_t^T (T_t - T_{t-1})
  Eigen::Vector3f dT2 = Eigen::Vector3f::Zero();           // R_t^T (T_t - 2 T_{t-1} + T_{t-2})
  Eigen::Matrix3f dR1 = Eigen::Matrix3f::Zero();           // R_t^T (R_t - R_{t-1})
  Eigen::Matrix3f dR2 = Eigen::Matrix3f::Zero();           // R_t^T (R_t - 2 R_{t-1} + R_{t-2})
  float inv_dt = 30.0f;
};

// The per-frame quantities from the head poses at t, t-1 and t-2 and the frame time dt
// (seconds, > 0). Throws std::invalid_argument for a dt that is not finite and positive.
InertialPoseFeatures inertial_pose_features(const anim::RigidPose& p0, const anim::RigidPose& p1,
                                            const anim::RigidPose& p2, double dt);

// Writes the kInertialInputs features of a point into `column`: rest position `rest`, strand
// root `root`, normalised index `u`, offsets o1 (t-1) and o2 (t-2).
void inertial_point_features(const InertialPoseFeatures& pose, const Eigen::Vector3f& rest,
                             const Eigen::Vector3f& root, float u, const Eigen::Vector3f& o1,
                             const Eigen::Vector3f& o2, float* column);

// Binary file (little-endian), sizes checked on read:
//   offset 0   8 bytes  "SSINERT1"
//          8   u32      version (1)
//         12   u32      L, the number of layers (1..15)
//         16   u32 x (L + 1)  widths, input first (first 28, last 3, each 1..4096)
//              f64      frame_seconds
//              f32 x 28 input_mean, f32 x 28 input_scale, f32 x 3 output_scale
//              per layer: f32 weights row-major (out x in), then f32 biases (out)
// and nothing after. Throws FileError naming the file (and the byte offset) when it cannot be
// written or read, has another size than its header says, a bad header, or a non-finite value.
void save_inertial_model(const std::filesystem::path& path, const InertialModel& model);
InertialModel load_inertial_model(const std::filesystem::path& path);

}  // namespace ss::dynamics
