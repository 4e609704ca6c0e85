#include "core/scene/image_layer.hpp"

namespace ss {

const char* image_semantic_name(ImageSemantic semantic) {
  switch (semantic) {
    case ImageSemantic::Photo:
      return "photo";
    case ImageSemantic::Mask:
      return "mask";
    case ImageSemantic::Orientation:
      return "orientation";
    case ImageSemantic::Variance:
      return "variance";
    case ImageSemantic::Confidence:
      return "confidence";
    case ImageSemantic::Other:
      return "other";
    case ImageSemantic::BodyMask:
      return "body_mask";
  }
  return "other";
}

}  // namespace ss
