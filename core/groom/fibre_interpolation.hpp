#pragma once
// Fibres interpolated from guide curves: each fibre root blends the shapes of its nearest guides,
// expressed in each guide root's local frame and re-expressed in the fibre root's frame, so the
// shapes follow the curvature of the head. Metres.
//
// The work splits by what it depends on, so regeneration after a guide edit is cheap:
//   roots (sample_scalp)            - the scalp mesh, count and seed;
//   ScalpFrameField, FibreBinding   - the roots and the guide roots (neighbours, weights, frames);
//   GuideShapes                     - the guide curves (rebuilt after every edit, G x N points);
//   interpolate_fibres              - all of the above plus the options; the only per-edit cost.
#include "core/geom/hair_volume.hpp"
#include "core/groom/scalp_sampling.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ss::groom {

enum class FibreWeighting : std::uint8_t {
  InverseDistance,         // w_i ~ 1 / d_i over the k nearest guide roots
  InverseSquaredDistance,  // w_i ~ 1 / d_i^2 (the HADES reference code)
  Barycentric,             // weights of the Delaunay triangle of guide roots holding the root
};
// "inverse-distance", "inverse-squared", "barycentric".
// Every weighting, in the enum's order (menus list them from here).
constexpr FibreWeighting kFibreWeightings[] = {FibreWeighting::InverseDistance,
                                               FibreWeighting::InverseSquaredDistance,
                                               FibreWeighting::Barycentric};
const char* fibre_weighting_name(FibreWeighting weighting);
// Parses a name of fibre_weighting_name; false (and *weighting untouched) for unknown names.
bool parse_fibre_weighting(const std::string& name, FibreWeighting* weighting);

// A smooth tangent field on the scalp that fixes the root frames. On the sphere (centre, any
// radius) it is the stereographic image of a constant plane field, v(u) = (1 - u.q) e +
// (u.e)(q - u) for the unit direction u from the centre, q = pole and e = along: continuous
// everywhere except at the pole, which should be a hairless point (the face).
struct ScalpFrameField {
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  Eigen::Vector3f pole = Eigen::Vector3f::UnitZ();   // unit
  Eigen::Vector3f along = Eigen::Vector3f::UnitY();  // unit, perpendicular to pole
};

// Field for scalp points (rows): centre from a least-squares sphere fit (the centroid when the
// fit is degenerate: fewer than four points, coplanar points), pole along face_direction, along =
// `up` made perpendicular to it. Throws std::invalid_argument when
// there are no points or the directions are zero, parallel or not finite.
ScalpFrameField fit_scalp_frame_field(const PointMatrix& points,
                                      const Eigen::Vector3f& face_direction = {0, 0, 1},
                                      const Eigen::Vector3f& up = {0, 1, 0});

// Orthonormal right-handed frame at a root with unit `normal`: columns tangent (the field's
// direction projected onto the tangent plane), bitangent = normal x tangent, normal.
Eigen::Matrix3f root_frame(const ScalpFrameField& field, const Eigen::Vector3f& root,
                           const Eigen::Vector3f& normal);

// Guides ready for blending, all with `points` points.
struct GuideShapes {
  std::uint32_t points = 0;
  PointMatrix roots;                    // G x 3
  std::vector<Eigen::Matrix3f> frames;  // G root frames
  PointMatrix world;                    // G * points x 3: the guide curves
  PointMatrix local;                    // G * points x 3: (p - root) in the guide's frame
  Eigen::VectorXf lengths;              // G arc lengths
  std::size_t size() const { return frames.size(); }
};

// Guides with exactly `points` points are taken as they are (so a fibre at a guide root
// reproduces it point for point); others are resampled uniformly in arc length. root_normals
// holds one unit normal per guide. Throws std::invalid_argument for an invalid or empty set,
// an empty guide, a normal count that differs from the guide count, non-finite or zero normals,
// or points outside [2, 65535].
GuideShapes prepare_guides(const StrandSetData& guides, const PointMatrix& root_normals,
                           const ScalpFrameField& field, std::uint32_t points);

struct BindingOptions {
  FibreWeighting weighting = FibreWeighting::InverseDistance;
  int neighbours = 4;  // k of the k-nearest weights, 1..4 (fewer when there are fewer guides)
};

// What each fibre takes from which guide: up to four guide indices with weights summing to 1
// (unused slots have weight 0), the nearest guide (the clumping target) and the root frame.
struct FibreBinding {
  static constexpr int kMaxGuides = 4;
  std::vector<std::array<std::uint32_t, kMaxGuides>> guides;
  std::vector<std::array<float, kMaxGuides>> weights;
  std::vector<std::uint32_t> nearest;
  std::vector<Eigen::Matrix3f> frames;
  PointMatrix guide_roots;  // the guide roots this binding was made for
  BindingOptions options;
  std::size_t size() const { return nearest.size(); }
  // True when made for exactly these guide roots and options (then it can be reused).
  bool matches(const PointMatrix& roots, const BindingOptions& other) const;
};

// Binds every root to the guides whose roots are `guide_roots` (G x 3): the k nearest guide roots
// (nanoflann KD-tree) weighted by inverse (squared) distance, or the Delaunay triangle of the
// guide roots containing the root in the stereographic projection of the frame field's sphere
// from its pole (circles are kept, so this is the spherical Delaunay triangulation); roots
// outside that triangulation, or with fewer than three guides, fall back to inverse distance.
// A root within 1e-7 m of a guide root takes that guide alone (weight 1). Throws
// std::invalid_argument for no guides, neighbours outside [1, 4] or non-finite roots.
FibreBinding bind_fibres(const ScalpSamples& roots, const PointMatrix& guide_roots,
                         const ScalpFrameField& field, const BindingOptions& options = {});

struct FibreOptions {
  std::uint32_t points = 100;        // per fibre; GuideShapes must have the same count
  float clump = 0.0f;                // [0, 1]: pull towards the nearest guide, reached at the tip
  float clump_profile = 1.0f;        // > 0: the pull at arc parameter t is clump * t^profile
  float frizz = 0.0f;                // >= 0: smooth noise amplitude at the tip, metres (linear
                                     // from zero at the root)
  float frizz_wavelength = 0.03f;    // > 0: noise knot spacing along the fibre, metres
  float length_variation = 0.0f;     // [0, 1): length scaled by 1 + v u, u uniform in [-1, 1)
  std::uint64_t seed = 1;            // frizz and length variation; fibre s uses stream s only
  bool contain = true;               // keep points inside the hair volume, when one is given
  float containment_margin = 5e-4f;  // how far inside the volume's boundary, metres
};

// Fibres of options.points points, one per root, root first, with root normals. Point k of fibre
// s is root_s + F_s sum_i w_i L_i(t), L_i the guide's local shape at the same arc parameter
// (scaled by the length factor; extrapolated along the last segment beyond the tip), then pulled
// towards the nearest guide (clump) and displaced by noise in the root frame (frizz). With a
// volume and options.contain, every point but the root whose volume field is above
// -containment_margin is moved down the field's gradient back inside (up to four steps).
// Fibre s depends only on its own data and (seed, s): identical for any thread count. Throws
// std::invalid_argument for a binding or guides that do not fit the roots, or bad options.
StrandSetData interpolate_fibres(const ScalpSamples& roots, const FibreBinding& binding,
                                 const GuideShapes& guides, const FibreOptions& options,
                                 const geom::HairVolume* volume = nullptr);

}  // namespace ss::groom
