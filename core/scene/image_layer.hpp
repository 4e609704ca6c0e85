#pragma once
// ImageLayer payload: per-camera 2D data (orientation maps, variance, masks, photos).
#include <cstdint>
#include <string>
#include <vector>

namespace ss {

// Mask is the hair mask (Neural Haircut's), BodyMask the person's silhouette.
enum class ImageSemantic { Photo, Mask, Orientation, Variance, Confidence, Other, BodyMask };
const char* image_semantic_name(ImageSemantic semantic);

struct ImageLayerData {
  ImageSemantic semantic = ImageSemantic::Photo;
  int camera_index = -1;  // camera of the rig this layer belongs to, -1 = none
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // row-major, top row first, channels interleaved
  std::string source_path;

  std::size_t expected_size() const { return static_cast<std::size_t>(width) * height * channels; }
};

}  // namespace ss
