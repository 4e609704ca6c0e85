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

std::vector<std::uint8_t> MeshData::face_labels() const {
  std::vector<std::uint8_t> out;
  if (!has_labels()) return out;
  out.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    std::uint8_t l[3] = {0, 0, 0};
    int i = 0;
    for (auto v : mesh.fv_range(f))
      if (i < 3) l[i++] = labels[static_cast<std::size_t>(v.idx())];
    const bool first_shared = l[0] == l[1] || l[0] == l[2];
    out.push_back(first_shared ? l[0] : l[1] == l[2] ? l[1] : 0);
  }
  return out;
}

std::array<float, 3> region_label_color(RegionLabel label) {
  switch (label) {
    case RegionLabel::Scalp:
      return {0.85f, 0.55f, 0.35f};
    case RegionLabel::Hair:
      return {0.40f, 0.26f, 0.16f};
    case RegionLabel::Body:
      return {0.55f, 0.62f, 0.72f};
    case RegionLabel::Face:
      return {0.86f, 0.72f, 0.62f};
    case RegionLabel::Unlabelled:
      break;
  }
  return {0.7f, 0.7f, 0.7f};
}

}  // namespace ss
