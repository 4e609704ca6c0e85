#pragma once
// The picture the Capture workspace shows for one camera: the photograph with its layers (hair
// mask, orientation hue, variance heat map, reprojected strands, mesh silhouette, orientation
// error) blended on the CPU, and the per-pixel readout under the cursor.
#include "core/io/png_image.hpp"
#include "core/scene/image_layer.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace ss {

// Per-pixel planes of one camera, all of the camera's size; null when absent. Orientation layers
// hold the angle in radians (bin · π / 180, π-periodic, 0 = vertical, π/2 = horizontal, x right,
// y down), variance layers radians squared, masks 0..1.
struct CaptureViewPlanes {
  int width = 0, height = 0;
  const Image8* photo = nullptr;  // grey, RGB or RGBA
  const ImageLayerData* hair_mask = nullptr;
  const ImageLayerData* orientation = nullptr;
  const ImageLayerData* variance = nullptr;
  const std::vector<float>* strand_angle = nullptr;          // NaN where no strand is visible
  const std::vector<std::uint8_t>* mesh_coverage = nullptr;  // > 127 where the mesh is
  const std::vector<float>* orientation_error = nullptr;     // radians in [0, π/2], NaN undefined
};

struct CaptureLayerToggles {
  bool photo = true, hair_mask = false, orientation = false, variance = false, strands = false,
       silhouette = false, error = false;
  float opacity = 0.7f;  // of every layer drawn over the photograph
};

// The orientation colour of an angle (radians, π-periodic): hue = angle / π around the colour
// wheel, as the viewport's direction colour mode and the orientation previews use.
Eigen::Vector3f orientation_hue(float angle);
// A perceptually ordered heat colour (black, purple, orange, yellow) for t in [0, 1].
Eigen::Vector3f heat_color(float t);

// The 2nd and 98th percentiles of a variance layer inside the mask (all pixels without one), the
// range the heat map spans. {0, 1} for an empty layer.
Eigen::Vector2f variance_display_range(const ImageLayerData& variance, const ImageLayerData* mask);

// Blends the toggled layers into an RGB image of planes.width x planes.height: the photograph
// (dark grey without one), then hair mask tint, orientation hue (inside the mask when there is
// one), variance heat, orientation error (0 green ... π/2 red), strands in their direction hue,
// silhouette outline. Throws std::invalid_argument when a plane's size differs.
Image8 compose_capture_view(const CaptureViewPlanes& planes, const CaptureLayerToggles& toggles);

// What the readout under the cursor shows; fields are empty where the plane is absent.
struct CapturePixelReadout {
  int x = 0, y = 0;
  std::optional<Eigen::Vector3f> rgb;  // photograph, 0..255
  std::optional<float> mask;
  std::optional<int> bin_degrees;
  std::optional<float> variance, confidence;  // confidence = 1 / Var²
  std::optional<float> strand_degrees, error_degrees;
};
// The readout at pixel (x, y); nullopt outside the image.
std::optional<CapturePixelReadout> read_capture_pixel(const CaptureViewPlanes& planes, int x,
                                                      int y);

}  // namespace ss
