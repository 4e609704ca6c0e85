#pragma once
// Small synthetic time-of-flight views for the scan tests: a body of ellipsoids (torso, head,
// nose, arms, a bag on one side so no turn looks like another) with a hair cap, turning about
// the vertical through `centre` and seen by a 176 x 144 pinhole. Hair pixels get large
// per-frame depth noise and low amplitude, silhouette pixels flicker as mixed (flying) pixels.
#include "core/scan/tof_capture.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace ss::test {

struct Ellipsoid {
  Eigen::Vector3d centre, radii;
  bool hair = false;
  double cap_below_y = 1e9;  // hair: only the part with y (down) below this is surface
};

struct SyntheticBody {
  Eigen::Vector3d centre{0.0, 0.0, 1.25};  // turning axis point, camera frame of view 0
  std::vector<Ellipsoid> parts;
  double wall = 3.2;  // background depth, beyond max_depth
};

inline SyntheticBody default_body() {
  SyntheticBody b;
  const Eigen::Vector3d c = b.centre;
  b.parts.push_back({c + Eigen::Vector3d(0, 0.22, 0), {0.17, 0.22, 0.11}});          // torso
  b.parts.push_back({c + Eigen::Vector3d(0, -0.12, 0), {0.075, 0.1, 0.09}});         // head
  b.parts.push_back({c + Eigen::Vector3d(0, -0.11, -0.088), {0.015, 0.025, 0.02}});  // nose
  b.parts.push_back({c + Eigen::Vector3d(-0.2, 0.2, 0.0), {0.045, 0.2, 0.05}});      // arm
  b.parts.push_back({c + Eigen::Vector3d(0.2, 0.2, 0.0), {0.045, 0.2, 0.05}});       // arm
  b.parts.push_back({c + Eigen::Vector3d(0.1, 0.25, 0.1), {0.07, 0.09, 0.05}});      // bag
  b.parts.push_back({c + Eigen::Vector3d(0, -0.135, 0.012),
                     {0.088, 0.1, 0.1},
                     true,
                     c.y() - 0.11});  // hair cap over the top and back of the head
  return b;
}

inline ss::scan::TofIntrinsics sr4000() {
  ss::scan::TofIntrinsics k;
  k.width = 176;
  k.height = 144;
  k.fx = k.fy = 220.0;
  k.cx = 88.0;
  k.cy = 72.0;
  return k;
}

// Nearest hit of the ray o + t d (t > 0) with the body; returns t or -1, sets hair.
inline double cast(const SyntheticBody& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   bool* hair) {
  double best = -1;
  for (const Ellipsoid& e : b.parts) {
    const Eigen::Vector3d oo = (o - e.centre).cwiseQuotient(e.radii);
    const Eigen::Vector3d dd = d.cwiseQuotient(e.radii);
    const double A = dd.squaredNorm(), B = oo.dot(dd), C = oo.squaredNorm() - 1;
    const double disc = B * B - A * C;
    if (disc < 0) continue;
    const double t = (-B - std::sqrt(disc)) / A;
    if (t <= 0) continue;
    if (e.hair && (o + t * d).y() > e.cap_below_y) continue;
    if (best < 0 || t < best) {
      best = t;
      *hair = e.hair;
    }
  }
  return best;
}

struct ViewTruth {
  std::vector<float> depth;        // noise-free, wall where nothing is hit
  std::vector<std::uint8_t> hair;  // per pixel
  std::vector<std::uint8_t> body;  // per pixel, body or hair hit
  Eigen::Isometry3d camera_to_common;
};

// The body turned by `angle` (radians about the camera y axis through centre).
inline ViewTruth render_truth(const SyntheticBody& b, const ss::scan::TofIntrinsics& k,
                              double angle) {
  ViewTruth v;
  const std::size_t n = std::size_t(k.width) * k.height;
  v.depth.assign(n, 0);
  v.hair.assign(n, 0);
  v.body.assign(n, 0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitY()).toRotationMatrix();
  // Camera point x = R (X - c) + c for body point X; the ray is moved into the body frame.
  const Eigen::Vector3d o = R.transpose() * (-b.centre) + b.centre;
  for (int y = 0; y < k.height; ++y)
    for (int x = 0; x < k.width; ++x) {
      const Eigen::Vector3d ray((x + 0.5 - k.cx) / k.fx, (y + 0.5 - k.cy) / k.fy, 1.0);
      bool hair = false;
      const double t = cast(b, o, R.transpose() * ray, &hair);
      const std::size_t i = std::size_t(y) * k.width + x;
      if (t > 0) {
        v.depth[i] = float(t);  // ray z component is 1, so t is the depth
        v.body[i] = 1;
        v.hair[i] = hair;
      } else {
        v.depth[i] = float(b.wall);
      }
    }
  v.camera_to_common = Eigen::Isometry3d::Identity();
  v.camera_to_common.linear() = R.transpose();
  v.camera_to_common.translation() = b.centre - R.transpose() * b.centre;
  return v;
}

struct NoiseModel {
  float body_sigma = 0.004f, hair_sigma = 0.02f;
  float body_amplitude = 0.7f, hair_amplitude = 0.25f, wall_amplitude = 0.3f;
  float flying_probability = 0.4f;  // per frame, for a silhouette pixel
};

// `frames` noisy frames of a view. Silhouette pixels (body next to wall) take, with
// flying_probability per frame, a random mix of body and wall depth.
inline ss::scan::TofView make_view(const ViewTruth& truth, const ss::scan::TofIntrinsics& k,
                                   int frames, unsigned seed, const NoiseModel& noise = {},
                                   const std::string& name = "view") {
  ss::scan::TofView view;
  view.name = name;
  view.intrinsics = k;
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  const int w = k.width, h = k.height;
  std::vector<std::uint8_t> silhouette(truth.body.size(), 0);
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const int i = y * w + x;
      if (truth.body[i] &&
          (!truth.body[i - 1] || !truth.body[i + 1] || !truth.body[i - w] || !truth.body[i + w]))
        silhouette[i] = 1;
    }
  for (int f = 0; f < frames; ++f) {
    ss::scan::TofFrame frame;
    frame.depth_m.resize(truth.depth.size());
    frame.amplitude.resize(truth.depth.size());
    for (std::size_t i = 0; i < truth.depth.size(); ++i) {
      float z = truth.depth[i], a = noise.wall_amplitude;
      if (truth.body[i]) {
        const bool hair = truth.hair[i];
        z += (hair ? noise.hair_sigma : noise.body_sigma) * gauss(rng);
        a = (hair ? noise.hair_amplitude : noise.body_amplitude) + 0.03f * gauss(rng);
        if (silhouette[i] && uni(rng) < noise.flying_probability) {
          const float mix = uni(rng);
          z = (1 - mix) * truth.depth[i] + mix * float(3.2);
        }
      }
      frame.depth_m[i] = z;
      frame.amplitude[i] = std::clamp(a, 0.0f, 1.0f);
    }
    view.frames.push_back(std::move(frame));
  }
  return view;
}

}  // namespace ss::test
