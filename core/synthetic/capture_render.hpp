#pragma once
// A deterministic CPU renderer for synthetic captures: a head mesh and hair strands seen through
// one calibrated camera, as a photograph (8-bit sRGB), hair and body masks, and the projected
// direction of the visible strand per pixel in the orientation-map convention. There is no GL in
// core/: triangles and strand segments are z-buffered on a supersampled grid, tile by tile on TBB,
// so the result does not depend on the number of threads. Metres, y up; cameras as COLMAP
// defines them (world-to-camera, +z forward, y down, principal point from the top-left corner).
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"
#include "core/scene/strand_set.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace ss::synthetic {

// A directional light that moves with the camera, so every view of a capture is lit alike.
struct CaptureLight {
  Eigen::Vector3f direction;  // towards the light, camera coordinates (x right, y down, +z ahead)
  Eigen::Vector3f color;      // linear RGB intensity
};

// A key light above and to the left of the lens and a weaker fill light from the right.
std::vector<CaptureLight> default_capture_lights();

struct CaptureRenderOptions {
  int samples = 3;               // supersamples per pixel along each axis, 1..8
  float strand_width = 1.4f;     // drawn strand width in pixels (0.05..16)
  float depth_bias = 5e-4f;      // metres a strand point may lie behind the mesh and still show,
                                 // so roots on the scalp do not flicker in and out
  std::uint64_t seed = 1;        // per-strand albedo and highlight variation
  float albedo_jitter = 0.5f;    // strand albedo scaled by a uniform factor in [1 - j, 1 + j]
  float shift_jitter = 0.06f;    // per-strand jitter of the highlight shifts (tangent units)
  float edge_darkening = 0.15f;  // darkening at a strand's edges (0 flat, 1 black rims)
  // Kajiya–Kay terms: diffuse sin(T, L) and two highlights sin(T', H)^exponent, T' the tangent
  // tilted along the hair-shell normal by the shift; the primary is white-ish and tilted towards
  // the root, the secondary tinted by the hair colour and tilted the other way.
  float diffuse = 1.0f;
  float primary_specular = 0.15f;
  float primary_shift = -0.12f;
  int primary_exponent = 32;  // an even number, 2..1024
  float secondary_specular = 0.12f;
  float secondary_shift = 0.1f;
  int secondary_exponent = 16;  // an even number, 2..1024
  float ambient = 0.12f;
  Eigen::Vector3f hair_color = Eigen::Vector3f(0.115f, 0.052f, 0.024f);  // used without colours
  Eigen::Vector3f skin_albedo = Eigen::Vector3f(0.58f, 0.38f, 0.29f);    // linear RGB
  Eigen::Vector3f background = Eigen::Vector3f(0.008f, 0.008f, 0.01f);   // linear RGB
  std::vector<CaptureLight> lights = default_capture_lights();
  bool fill_mask_holes = true;  // hair mask: also set pixels whose four neighbours are hair
};

struct CaptureImage {
  int width = 0, height = 0;            // the camera's image size
  std::vector<std::uint8_t> rgb;        // width * height * 3, sRGB, top row first
  std::vector<std::uint8_t> hair_mask;  // 255 where strands are the front surface in more than
                                        // half the samples (plus filled holes), else 0
  std::vector<std::uint8_t> body_mask;  // 255 where the mesh covers more than half the samples,
                                        // whether or not hair lies in front of it, else 0
  // Per pixel the image direction of the visible strand, radians in [0, pi): the strand runs along
  // (sin a, cos a) in pixel coordinates, x right, y down (0 vertical, pi/2 horizontal), as
  // orientation maps store it. The strand is the one seen in most of the pixel's samples (ties: the
  // nearer), its direction that of its nearest visible segment. NaN where no strand is visible or
  // the segment projects to a point.
  std::vector<float> direction;
};

// Renders `strands` (any count, root first) and the optional `mesh` through `camera` at the
// camera's size. The mesh is rasterised with perspective-correct depth and Gouraud-interpolated
// Lambert shading (two-sided, skin albedo, ambient + lights); strands are capsule-shaped segments
// strand_width pixels wide, depth-tested against the mesh (with depth_bias) and each other, shaded
// per vertex with Kajiya–Kay (stored colours, or hair_color, times a seeded per-strand factor) and
// darkened towards their edges; samples are averaged per pixel in linear RGB and encoded as sRGB.
// Lens distortion of the camera model is applied to every vertex (segments and triangles stay
// straight between them); vertices nearer than 1 mm to the camera plane are clipped, and points
// whose distorted position is meaningless (far outside the image) drop their segments. Identical
// bytes for any thread count. Throws std::invalid_argument for invalid strands or options, a camera
// with a non-positive or larger than 16384 size, non-positive focal lengths, a zero quaternion,
// non-finite values or a distortion vector of the wrong length.
CaptureImage render_capture(const Camera& camera, const MeshData* mesh,
                            const StrandSetData& strands, const CaptureRenderOptions& options = {});

// The direction and mask passes of render_capture alone (rgb left empty): the same visibility, the
// same direction image, several times cheaper.
CaptureImage render_strand_directions(const Camera& camera, const MeshData* mesh,
                                      const StrandSetData& strands,
                                      const CaptureRenderOptions& options = {});

}  // namespace ss::synthetic
