#pragma once
// COLMAP sparse models (cameras, images, points3D; text or binary) to and from a CameraRigData.
// COLMAP keeps intrinsics per camera and poses per image; a rig holds one ss::Camera per image
// with the intrinsics of its COLMAP camera copied in. Conventions are COLMAP's own (see
// camera_rig.hpp): world-to-camera quaternion and translation, +z forward, y down, principal
// point measured from the top-left pixel corner. The layouts are described in
// docs/camera-formats.md.
#include "core/scene/camera_rig.hpp"
#include "core/scene/strand_set.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace ss {

struct ColmapModel {
  // One camera per registered image, in increasing image id; name = the image's NAME,
  // image_path = images_dir / NAME when an images folder was given, else empty.
  CameraRigData rig;
  PointMatrix points;                               // N x 3 sparse points, model units
  std::vector<std::array<std::uint8_t, 3>> colors;  // N sRGB colours of the points
};

// Reads a COLMAP sparse model. `model` is the model folder or any of its files. A folder is
// read as binary when it holds cameras.bin and images.bin, else as text (cameras.txt,
// images.txt); a file selects the format by its extension. points3D is optional (no points
// when it is missing). Supports the camera models SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL
// and OPENCV. Throws FileError naming the file and line (text) or byte offset (binary) on any
// malformed, truncated or inconsistent input: other camera models, unknown or duplicate ids,
// non-finite numbers, non-positive image sizes or focal lengths, zero quaternions, point tracks
// referring to missing images or 2D points, counts larger than the file can hold.
ColmapModel read_colmap_model(const std::filesystem::path& model,
                              const std::filesystem::path& images_dir = {});

// Writes `rig` as a COLMAP text model into `folder` (created if missing): cameras.txt with one
// camera per rig camera (ids 1..N), images.txt with image i using camera i and NAME = the
// camera's name (or its image file name, or "camera_<i>"), no 2D points, and an empty
// points3D.txt. Each file is written atomically; numbers use the shortest form that reads back
// to the same double. Throws FileError, before writing anything, when a camera cannot be
// represented (non-positive size or focal length, non-finite values, a distortion vector of the
// wrong length, fx != fy for a single-focal model, a zero quaternion, a name with control
// characters or surrounding spaces).
void write_colmap_text(const CameraRigData& rig, const std::filesystem::path& folder);

}  // namespace ss
