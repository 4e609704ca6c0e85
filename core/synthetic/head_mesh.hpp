#pragma once
// Procedural head-and-bust mesh for the demo scene: a smooth union of ellipsoids and capsules
// (cranium, face, nose, ears, neck, shoulders, chest) meshed by marching tetrahedra. Metres, y up,
// the face looks towards +z, the centre of the cranium is at the origin.
#include "core/scene/mesh.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace ss::synthetic {

struct HeadParams {
  std::uint64_t seed = 1;        // drives the small shape variation below
  int resolution = 48;           // marching grid cells across the head height (cell = height / res)
  float head_height = 0.23f;     // crown to chin, metres
  float head_width = 0.16f;      // cranium width without the ears, metres
  float head_depth = 0.20f;      // forehead to back of the head, metres
  float shoulder_width = 0.40f;  // across the shoulders, metres
  float bust_bottom = -0.45f;    // height of the flat cut closing the bust, metres
  float variation = 0.03f;       // relative seed-driven jitter of the proportions (0 = canonical)
  int smoothing_iterations = 3;  // tangential relaxation passes (vertices stay on the surface)
};

// The analytic implicit surface make_head_bust meshes. distance() is a signed distance estimate
// (metres, negative inside, roughly 1-Lipschitz), exact enough near the surface for projection and
// collision; far from the body it may return a lower bound instead.
class HeadShape {
 public:
  explicit HeadShape(const HeadParams& params = {});

  float distance(const Eigen::Vector3f& p) const;
  // Unit outward normal of the level set through p (finite differences of distance()).
  Eigen::Vector3f gradient(const Eigen::Vector3f& p) const;
  // Region the surface point p belongs to: Scalp (hair-bearing skin of the cranium), Face (rest of
  // the head: face, ears) or Body (neck, shoulders, chest, the bottom cut).
  RegionLabel region(const Eigen::Vector3f& p) const;
  // Axis-aligned box containing the whole surface, metres.
  Eigen::Vector3f box_min() const { return box_min_; }
  Eigen::Vector3f box_max() const { return box_max_; }

 private:
  float head_part(const Eigen::Vector3f& p) const;
  float body_part(const Eigen::Vector3f& p) const;
  bool in_hairline(const Eigen::Vector3f& p) const;

  struct Ellipsoid {
    Eigen::Vector3f c, r, inv_r, inv_r2;
    float bound;  // largest radius, for the quick bounding-sphere rejection
  };
  struct Capsule {
    Eigen::Vector3f a, b;
    float ra, rb;
  };
  static Ellipsoid ellipsoid(const Eigen::Vector3f& c, const Eigen::Vector3f& r);

  Ellipsoid cranium_, face_, jaw_, chin_, brow_, cheek_[2], nostrils_, lips_, ear_[2], eye_[2],
      socket_[2];
  Capsule nose_, neck_, shoulder_[2];
  Ellipsoid chest_;
  Eigen::Vector3f head_centre_, features_centre_;
  float features_bound_ = 0, nose_bound_ = 0;
  float head_bound_ = 0;
  float bottom_ = 0;
  float body_top_ = 0;
  float hairline_front_ = 0, hairline_side_ = 0, hairline_back_ = 0;
  Eigen::Vector3f box_min_, box_max_;
};

// Head + neck + shoulders as one closed, manifold triangle mesh with vertex and face normals and a
// RegionLabel per vertex (Scalp, Face, Body). Deterministic for given params (any thread count).
MeshData make_head_bust(const HeadParams& params = {});

}  // namespace ss::synthetic
