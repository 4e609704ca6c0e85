#include "core/scene/mesh.hpp"

#include <algorithm>

namespace ss {

const char* region_label_name(RegionLabel label) {
  switch (label) {
    case RegionLabel::Unlabelled:
      return "unlabelled";
    case RegionLabel::Scalp:
      return "scalp";
    case RegionLabel::Hair:
      return "hair";
    case RegionLabel::Body:
      return "body";
    case RegionLabel::Face:
      return "face";
  }
  return "unknown";
}

void MeshData::update_normals() {
  mesh.request_face_normals();
  mesh.request_vertex_normals();
  mesh.update_normals();
}

std::size_t MeshData::count_label(RegionLabel label) const {
  return static_cast<std::size_t>(
      std::count(labels.begin(), labels.end(), static_cast<std::uint8_t>(label)));
}

}  // namespace ss
