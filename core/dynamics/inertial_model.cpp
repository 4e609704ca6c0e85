#include "core/dynamics/inertial_model.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>

namespace ss::dynamics {

namespace {

constexpr char kMagic[8] = {'S', 'S', 'I', 'N', 'E', 'R', 'T', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr int kMaxWidth = 4096;
constexpr std::size_t kMaxLayers = 15;

void check_inputs(const InertialModel& model, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                  const char* who) {
  if (model.weights.empty()) throw std::invalid_argument(std::string(who) + ": empty model");
  if (inputs.rows() != kInertialInputs)
    throw std::invalid_argument(std::string(who) + ": inputs have " +
                                std::to_string(inputs.rows()) + " rows, the model takes " +
                                std::to_string(kInertialInputs));
}

// Axis-angle vector of a unit quaternion, the short way round.
Eigen::Vector3f axis_angle(Eigen::Quaternionf q) {
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Eigen::Vector3f v = q.vec();
  const float s = v.norm();
  if (!(s > 1e-12f)) return 2.0f * v;  // small angles: angle ~ 2 |v|
  return (2.0f * std::atan2(s, q.w()) / s) * v;
}

}  // namespace

std::size_t InertialModel::parameter_count() const {
  std::size_t n = 0;
  for (std::size_t l = 0; l < weights.size(); ++l)
    n += static_cast<std::size_t>(weights[l].size() + biases[l].size());
  return n;
}

std::string InertialModel::validate() const {
  if (widths.size() < 2 || widths.size() > kMaxLayers + 1)
    return "the model needs 1 to " + std::to_string(kMaxLayers) + " layers";
  if (widths.front() != kInertialInputs)
    return "the model takes " + std::to_string(widths.front()) + " inputs, not " +
           std::to_string(kInertialInputs);
  if (widths.back() != kInertialOutputs)
    return "the model gives " + std::to_string(widths.back()) + " outputs, not " +
           std::to_string(kInertialOutputs);
  for (int w : widths)
    if (w < 1 || w > kMaxWidth) return "layer width " + std::to_string(w) + " outside [1, 4096]";
  const std::size_t L = widths.size() - 1;
  if (weights.size() != L || biases.size() != L) return "layer count disagrees with the widths";
  for (std::size_t l = 0; l < L; ++l) {
    if (weights[l].rows() != widths[l + 1] || weights[l].cols() != widths[l] ||
        biases[l].size() != widths[l + 1])
      return "layer " + std::to_string(l) + " has the wrong size";
    if (!weights[l].allFinite() || !biases[l].allFinite())
      return "layer " + std::to_string(l) + " has a non-finite value";
  }
  if (input_mean.size() != kInertialInputs || input_scale.size() != kInertialInputs ||
      output_scale.size() != kInertialOutputs)
    return "normalisation has the wrong size";
  if (!input_mean.allFinite() || !input_scale.allFinite() || !output_scale.allFinite())
    return "normalisation has a non-finite value";
  if ((input_scale.array() <= 0).any() || (output_scale.array() <= 0).any())
    return "normalisation scales must be positive";
  if (!std::isfinite(frame_seconds) || !(frame_seconds > 0))
    return "frame_seconds must be finite and positive";
  return "";
}

InertialModel make_inertial_model(const std::vector<int>& hidden, std::uint64_t seed) {
  if (hidden.size() + 1 > kMaxLayers)
    throw std::invalid_argument("make_inertial_model: at most 14 hidden layers");
  InertialModel m;
  m.widths.push_back(kInertialInputs);
  for (int h : hidden) {
    if (h < 1 || h > kMaxWidth)
      throw std::invalid_argument("make_inertial_model: hidden width " + std::to_string(h) +
                                  " outside [1, 4096]");
    m.widths.push_back(h);
  }
  m.widths.push_back(kInertialOutputs);
  // Our own uniform mapping of the raw 64-bit stream: std::uniform_real_distribution differs
  // between standard libraries, and the weights should not.
  std::mt19937_64 rng(seed);
  const auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (std::size_t l = 0; l + 1 < m.widths.size(); ++l) {
    const int in = m.widths[l], out = m.widths[l + 1];
    const double a = std::sqrt(6.0 / (in + out));
    Eigen::MatrixXf W(out, in);
    for (int r = 0; r < out; ++r)
      for (int c = 0; c < in; ++c) W(r, c) = static_cast<float>((2.0 * uniform() - 1.0) * a);
    m.weights.push_back(std::move(W));
    m.biases.push_back(Eigen::VectorXf::Zero(out));
  }
  return m;
}

void inertial_forward(const InertialModel& model, const Eigen::Ref<const Eigen::MatrixXf>& inputs,
                      Eigen::MatrixXf* outputs) {
  check_inputs(model, inputs, "inertial_forward");
  Eigen::MatrixXf a =
      ((inputs.colwise() - model.input_mean).array().colwise() * model.input_scale.array())
          .matrix();
  const std::size_t L = model.weights.size();
  for (std::size_t l = 0; l < L; ++l) {
    Eigen::MatrixXf z = model.weights[l] * a;
    z.colwise() += model.biases[l];
    if (l + 1 < L) z = z.array().tanh().matrix();
    a = std::move(z);
  }
  *outputs = std::move(a);
}

double inertial_loss_and_gradient(const InertialModel& model, const Eigen::MatrixXf& inputs,
                                  const Eigen::MatrixXf& targets, InertialGradient* gradient) {
  check_inputs(model, inputs, "inertial_loss_and_gradient");
  if (targets.rows() != kInertialOutputs || targets.cols() != inputs.cols() || inputs.cols() == 0)
    throw std::invalid_argument("inertial_loss_and_gradient: targets must be 3 x batch");
  const std::size_t L = model.weights.size();
  const float B = static_cast<float>(inputs.cols());
  // Activations of every layer, input first.
  std::vector<Eigen::MatrixXf> act(L + 1);
  act[0] = ((inputs.colwise() - model.input_mean).array().colwise() * model.input_scale.array())
               .matrix();
  for (std::size_t l = 0; l < L; ++l) {
    Eigen::MatrixXf z = model.weights[l] * act[l];
    z.colwise() += model.biases[l];
    act[l + 1] = l + 1 < L ? Eigen::MatrixXf(z.array().tanh().matrix()) : std::move(z);
  }
  Eigen::MatrixXf delta = act[L] - targets;
  const double loss = 0.5 * static_cast<double>(delta.squaredNorm()) / B;
  gradient->weights.resize(L);
  gradient->biases.resize(L);
  delta /= B;
  for (std::size_t l = L; l-- > 0;) {
    gradient->weights[l].noalias() = delta * act[l].transpose();
    gradient->biases[l] = delta.rowwise().sum();
    if (l == 0) break;
    Eigen::MatrixXf back = model.weights[l].transpose() * delta;
    delta = (back.array() * (1.0f - act[l].array().square())).matrix();  // tanh' = 1 - tanh^2
  }
  return loss;
}

InertialPoseFeatures inertial_pose_features(const anim::RigidPose& p0, const anim::RigidPose& p1,
                                            const anim::RigidPose& p2, double dt) {
  const Eigen::Quaternionf &q0 = p0.rotation, &q1 = p1.rotation, &q2 = p2.rotation;
  const Eigen::Vector3f &t0 = p0.translation, &t1 = p1.translation, &t2 = p2.translation;
  if (!std::isfinite(dt) || !(dt > 0))
    throw std::invalid_argument("inertial_pose_features: dt must be finite and positive");
  InertialPoseFeatures f;
  const Eigen::Matrix3f R0 = q0.normalized().toRotationMatrix();
  const Eigen::Matrix3f R1 = q1.normalized().toRotationMatrix();
  const Eigen::Matrix3f R2 = q2.normalized().toRotationMatrix();
  const Eigen::Matrix3f Rt = R0.transpose();
  f.turn1 = axis_angle((q0.normalized().conjugate() * q1.normalized()).normalized());
  f.turn2 = axis_angle((q0.normalized().conjugate() * q2.normalized()).normalized());
  const Eigen::Vector3f down(0, -1, 0);
  f.gravity_turn = Rt * down - down;
  f.dT1 = Rt * (t0 - t1);
  f.dT2 = Rt * (t0 - 2.0f * t1 + t2);
  f.dR1 = Rt * (R0 - R1);
  f.dR2 = Rt * (R0 - 2.0f * R1 + R2);
  f.inv_dt = static_cast<float>(1.0 / dt);
  return f;
}

void inertial_point_features(const InertialPoseFeatures& pose, const Eigen::Vector3f& rest,
                             const Eigen::Vector3f& root, float u, const Eigen::Vector3f& o1,
                             const Eigen::Vector3f& o2, float* c) {
  const Eigen::Vector3f rel = rest - root;
  const Eigen::Vector3f dv = o1 - o2;
  const Eigen::Vector3f vel = (pose.dR1 * root + pose.dT1) * pose.inv_dt;
  const Eigen::Vector3f acc = (pose.dR2 * root + pose.dT2) * (pose.inv_dt * pose.inv_dt);
  const Eigen::Vector3f* groups[] = {&rest,       &rel,        nullptr, &o1,  &dv,
                                     &pose.turn1, &pose.turn2, &vel,    &acc, &pose.gravity_turn};
  int k = 0;
  for (const Eigen::Vector3f* g : groups) {
    if (!g) {
      c[k++] = u;
      continue;
    }
    c[k++] = g->x();
    c[k++] = g->y();
    c[k++] = g->z();
  }
}

void save_inertial_model(const std::filesystem::path& path, const InertialModel& model) {
  const std::string problem = model.validate();
  if (!problem.empty()) throw FileError(path, "cannot save an invalid model: " + problem);
  std::vector<std::uint8_t> bytes;
  const auto put = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes.insert(bytes.end(), b, b + n);
  };
  const auto put_u32 = [&](std::uint32_t v) { put(&v, 4); };
  const auto put_floats = [&](const float* p, std::size_t n) { put(p, 4 * n); };
  put(kMagic, 8);
  put_u32(kVersion);
  put_u32(static_cast<std::uint32_t>(model.layer_count()));
  for (int w : model.widths) put_u32(static_cast<std::uint32_t>(w));
  put(&model.frame_seconds, 8);
  put_floats(model.input_mean.data(), kInertialInputs);
  put_floats(model.input_scale.data(), kInertialInputs);
  put_floats(model.output_scale.data(), kInertialOutputs);
  for (std::size_t l = 0; l < model.layer_count(); ++l) {
    const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> W =
        model.weights[l];
    put_floats(W.data(), static_cast<std::size_t>(W.size()));
    put_floats(model.biases[l].data(), static_cast<std::size_t>(model.biases[l].size()));
  }
  write_file_atomic(path, std::span<const std::uint8_t>(bytes));
}

InertialModel load_inertial_model(const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  std::size_t at = 0;
  const auto need = [&](std::size_t n, const char* what) {
    if (bytes.size() - at < n)
      throw FileError::at_offset(path, at,
                                 std::string("truncated: ") + what + " needs " + std::to_string(n) +
                                     " bytes, " + std::to_string(bytes.size() - at) + " left");
  };
  const auto get_u32 = [&](const char* what) {
    need(4, what);
    std::uint32_t v;
    std::memcpy(&v, bytes.data() + at, 4);
    at += 4;
    return v;
  };
  const auto get_floats = [&](float* dst, std::size_t n, const char* what) {
    need(4 * n, what);
    for (std::size_t i = 0; i < n; ++i) {
      std::memcpy(dst + i, bytes.data() + at, 4);
      if (!std::isfinite(dst[i]))
        throw FileError::at_offset(path, at, std::string("non-finite value in ") + what);
      at += 4;
    }
  };
  need(8, "the magic");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw FileError::at_offset(path, 0, "not an inertial model (no SSINERT1 magic)");
  at = 8;
  const std::uint32_t version = get_u32("the version");
  if (version != kVersion)
    throw FileError::at_offset(path, 8, "version " + std::to_string(version) + ", expected 1");
  const std::size_t layer_at = at;
  const std::uint32_t L = get_u32("the layer count");
  if (L < 1 || L > kMaxLayers)
    throw FileError::at_offset(path, layer_at,
                               "layer count " + std::to_string(L) + " outside [1, 15]");
  InertialModel m;
  for (std::uint32_t l = 0; l <= L; ++l) {
    const std::size_t w_at = at;
    const std::uint32_t w = get_u32("a layer width");
    if (w < 1 || w > static_cast<std::uint32_t>(kMaxWidth))
      throw FileError::at_offset(path, w_at,
                                 "layer width " + std::to_string(w) + " outside [1, 4096]");
    m.widths.push_back(static_cast<int>(w));
  }
  if (m.widths.front() != kInertialInputs || m.widths.back() != kInertialOutputs)
    throw FileError::at_offset(path, 16,
                               "the model maps " + std::to_string(m.widths.front()) +
                                   " inputs to " + std::to_string(m.widths.back()) +
                                   " outputs, not 28 to 3");
  // The whole size is known now: say so before reading values.
  std::size_t expected = at + 8 + 4 * (2 * kInertialInputs + kInertialOutputs);
  for (std::uint32_t l = 0; l < L; ++l)
    expected += 4 * (static_cast<std::size_t>(m.widths[l]) + 1) * m.widths[l + 1];
  if (bytes.size() != expected)
    throw FileError::at_offset(path, std::min(bytes.size(), expected),
                               "file is " + std::to_string(bytes.size()) +
                                   " bytes, its header says " + std::to_string(expected));
  const std::size_t fs_at = at;
  std::memcpy(&m.frame_seconds, bytes.data() + at, 8);
  at += 8;
  if (!std::isfinite(m.frame_seconds) || !(m.frame_seconds > 0))
    throw FileError::at_offset(path, fs_at, "frame_seconds must be finite and positive");
  get_floats(m.input_mean.data(), kInertialInputs, "input_mean");
  const std::size_t scale_at = at;
  get_floats(m.input_scale.data(), kInertialInputs, "input_scale");
  const std::size_t out_at = at;
  get_floats(m.output_scale.data(), kInertialOutputs, "output_scale");
  if ((m.input_scale.array() <= 0).any())
    throw FileError::at_offset(path, scale_at, "input_scale must be positive");
  if ((m.output_scale.array() <= 0).any())
    throw FileError::at_offset(path, out_at, "output_scale must be positive");
  for (std::uint32_t l = 0; l < L; ++l) {
    const int in = m.widths[l], out = m.widths[l + 1];
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> W(out, in);
    get_floats(W.data(), static_cast<std::size_t>(W.size()), "the weights");
    Eigen::VectorXf b(out);
    get_floats(b.data(), static_cast<std::size_t>(out), "the biases");
    m.weights.push_back(W);
    m.biases.push_back(std::move(b));
  }
  const std::string problem = m.validate();
  if (!problem.empty()) throw FileError(path, problem);
  return m;
}

}  // namespace ss::dynamics
