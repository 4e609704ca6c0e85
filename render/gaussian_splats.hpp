#pragma once
// Strands as strand-bound 3D Gaussians (seed 001 eq. 5) and the CPU side of splatting them: the
// EWA projection of a 3D covariance to a pixel covariance, the 2D Mip filter (seed 001 eq. 9) and
// a stable back-to-front depth order. No GL here: the GL backend evaluates the same per-splat
// formulas in resources/shaders/gaussian.vert, and these functions are their reference.
// Conventions: metres, right-handed, y up; pixels measured from the top-left corner with +y down
// (as ViewCamera::project); covariances in metres² (3D) and pixels² (2D).
#include "core/scene/strand_set.hpp"
#include "render/view_camera.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace ss {

using QuaternionMatrix = Eigen::Matrix<float, Eigen::Dynamic, 4, Eigen::RowMajor>;

// One Gaussian per strand segment, as structure of arrays, in the strand set's coordinates.
struct StrandGaussians {
  PointMatrix centres;         // G x 3, segment midpoints (P_i + P_{i+1}) / 2, metres
  PointMatrix scales;          // G x 3, standard deviations (|P_{i+1} - P_i| / 2, r, r), metres
  QuaternionMatrix rotations;  // G x 4, unit quaternions (w, x, y, z) taking +x onto the segment
  Eigen::VectorXf opacities;   // G, 1 for every strand-bound Gaussian (eq. 5)
  // G x 3 linear RGB: the mean of the segment's two stored point colours when the set has
  // colours, otherwise the default colour.
  PointMatrix colours;
  bool has_colours = false;                  // whether `colours` came from the set
  Eigen::VectorXf params;                    // G, arc parameter of the midpoint: 0 root, 1 tip
  std::vector<std::uint32_t> strands;        // G, the strand each Gaussian belongs to
  std::vector<std::uint32_t> strand_prefix;  // K + 1: Gaussians of the first k strands taken

  std::size_t size() const { return strands.size(); }
  // Gaussians of the first ceil(fraction · K) strands taken (at least one strand when any exist):
  // the level of detail is a prefix of the arrays.
  std::size_t count_for(float fraction) const;
  // The half segment R · (s_x, 0, 0): the Gaussian's long semi-axis in metres.
  Eigen::Vector3f half_axis(std::size_t g) const;
  // Σ = R S Sᵀ Rᵀ of Gaussian g, metres².
  Eigen::Matrix3f covariance(std::size_t g) const;
};

// The Gaussians of `strands` with hair radius `radius_m` (metres), strands taken in `order` (every
// strand in index order when empty), segments root to tip. Segments with a non-finite end point or
// of zero length have no extent to splat and are left out (the rest of the strand is kept).
// Throws std::invalid_argument naming the problem for a non-positive or non-finite radius, offsets
// that do not partition the points, colours of the wrong size, or an order naming no strand.
StrandGaussians strand_gaussians(const StrandSetData& strands, float radius_m,
                                 const Eigen::Vector3f& default_colour,
                                 const std::vector<std::uint32_t>& order = {});

// The unit quaternion of the shortest rotation taking +x onto `direction` (any length); identity
// for a zero or non-finite direction.
Eigen::Quaternionf x_axis_rotation(const Eigen::Vector3f& direction);

// Σ = R S Sᵀ Rᵀ for rotation R and per-axis standard deviations S (metres), in metres².
Eigen::Matrix3f gaussian_covariance(const Eigen::Quaternionf& rotation,
                                    const Eigen::Vector3f& scales);

// Σ of the Gaussian bound to the segment p0 -> p1 with hair radius r (eq. 5), metres²:
// variance (|p1 - p0| / 2)² along the segment and r² across it.
Eigen::Matrix3f segment_covariance(const Eigen::Vector3f& p0, const Eigen::Vector3f& p1,
                                   float radius_m);

// The 2 x 3 Jacobian of the pixel position (ViewCamera::project: top-left origin, +y down) with
// respect to the world point, at `world`, in pixels per metre. This is J·W of 3D Gaussian
// Splatting (perspective Jacobian times the view rotation) written for any projection matrix, so
// off-centre principal points are exact. Zero when the point is not in front of the camera
// (clip w <= 0).
Eigen::Matrix<float, 2, 3> pixel_jacobian(const ViewCamera& camera, const Eigen::Vector3f& world);

// The EWA splat: the pixel covariance Σ2D = J Σ Jᵀ (pixels²) of a world Gaussian with centre
// `centre` and covariance `covariance` (metres²), J the pixel Jacobian at the centre.
Eigen::Matrix2f project_covariance(const ViewCamera& camera, const Eigen::Vector3f& centre,
                                   const Eigen::Matrix3f& covariance);

struct MipFiltered {
  Eigen::Matrix2f covariance;  // pixels²
  float opacity_scale = 1.f;   // multiplies the Gaussian's opacity
};

// The 2D Mip filter (seed 001 eq. 9): Σ2D + s·I with s in pixels² (0.1 covers about one pixel),
// and the opacity scale sqrt(det Σ2D / det(Σ2D + s·I)), which keeps the splat's integral
// (opacity · 2π · sqrt(det Σ)) unchanged so thin strands neither thicken nor vanish when small on
// screen. s <= 0 returns Σ2D unchanged with scale 1; a singular Σ2D gets scale 0.
MipFiltered mip_filter(const Eigen::Matrix2f& covariance_2d, float s_px2);

// The 1σ semi-axes of the 2D Gaussian (columns: major, then minor), in pixels, along the
// eigenvectors of the symmetric `covariance_2d`; negative eigenvalues count as 0. The splat quad
// spans ±3 of each.
Eigen::Matrix2f splat_semi_axes(const Eigen::Matrix2f& covariance_2d);

// The splat's alpha at `offset_px` from its centre: opacity · exp(-½ dᵀ Σ⁻¹ d); 0 for a singular
// or non-finite Σ.
float splat_alpha(const Eigen::Matrix2f& covariance_2d, float opacity,
                  const Eigen::Vector2f& offset_px);

// Distances in front of the camera (eye-space -z, metres) of the first `count` rows of
// `centres` (model coordinates) under `model_view` (model -> eye).
std::vector<float> view_depths(const PointMatrix& centres, std::size_t count,
                               const Eigen::Matrix4f& model_view);

// Indices 0 .. depths.size()-1 in back-to-front drawing order: decreasing depth, equal depths in
// increasing index order (a stable LSD radix sort on the float bits, so the order is exactly
// reproducible). NaN counts as farthest.
std::vector<std::uint32_t> back_to_front_order(const std::vector<float>& depths);

}  // namespace ss
