#include "core/scene/mesh.hpp"

#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <mutex>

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

namespace {

std::mutex quiet_mutex;
int quiet_count = 0;  // live QuietOpenMesh objects
bool err_was_enabled = true, log_was_enabled = true;

}  // namespace

QuietOpenMesh::QuietOpenMesh() {
  const std::lock_guard<std::mutex> lock(quiet_mutex);
  if (quiet_count++ == 0) {
    err_was_enabled = omerr().is_enabled();
    log_was_enabled = omlog().is_enabled();
    omerr().disable();
    omlog().disable();
  }
}

QuietOpenMesh::~QuietOpenMesh() {
  const std::lock_guard<std::mutex> lock(quiet_mutex);
  if (--quiet_count == 0) {
    if (err_was_enabled) omerr().enable();
    if (log_was_enabled) omlog().enable();
  }
}

}  // namespace ss
