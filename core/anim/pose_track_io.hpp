#pragma once
// Pose tracks (world-from-head rotation + translation per frame, fixed frame rate) in and out:
// JSON and CSV (docs/animation-formats.md) and the animation of one node of a glTF 2.0 file
// (.gltf or .glb, through tinygltf). Metres, y up, quaternions (w, x, y, z).
//
// Readers check every value: a NaN or infinity is a FileError naming the file and the line
// (CSV), the frame (JSON) or the key (glTF). Rotations that are nearly but not exactly
// rotations are repaired and reported in the warnings: a quaternion whose norm is off by more
// than 1e-4 is normalised, a 3x3 matrix that is not orthonormal (|M^T M - I| above 1e-4) is
// replaced by the nearest rotation. A zero quaternion, a singular matrix or a reflection
// (det < 0) is an error.
#include "core/scene/pose_track.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <filesystem>
#include <string>
#include <vector>

namespace ss::anim {

struct PoseTrackFile {
  PoseTrackData track;
  std::vector<std::string> warnings;  // one line per kind of repair, naming the file
};

struct PoseTrackReadOptions {
  double frames_per_second = 0;  // glTF sampling rate (0: 30); for JSON/CSV overrides the file's
  std::string gltf_node;         // glTF: the animated node by name (empty: the first node the
                                 // animation rotates or translates)
  int gltf_animation = 0;        // glTF: index of the animation
};

// The nearest rotation to m (polar decomposition through the SVD), as a unit quaternion. Sets
// *deviation to max |M^T M - I| (0 for an exact rotation). Throws std::invalid_argument for a
// non-finite, singular (det below 1e-6 in magnitude) or reflecting (det < 0) matrix.
Eigen::Quaternionf nearest_rotation(const Eigen::Matrix3d& m, double* deviation = nullptr);

// Normalises every quaternion of the track and returns one warning (prefixed by `source`) when
// any norm was off by more than 1e-4. Throws std::invalid_argument naming the frame for a
// non-finite or zero quaternion, a non-finite translation, a rotation/translation count mismatch
// or a frame rate that is not finite and positive.
std::vector<std::string> repair_pose_track(PoseTrackData& track, const std::string& source);

// By extension: .json, .csv, .gltf, .glb (any case). FileError for other extensions.
PoseTrackFile read_pose_track(const std::filesystem::path& path,
                              const PoseTrackReadOptions& options = {});
PoseTrackFile read_pose_track_json(const std::filesystem::path& path,
                                   const PoseTrackReadOptions& options = {});
PoseTrackFile read_pose_track_csv(const std::filesystem::path& path,
                                  const PoseTrackReadOptions& options = {});
// The chosen node's rotation and translation channels (LINEAR, STEP or CUBICSPLINE) sampled at
// the frame rate from the first to the last key; a path without a channel keeps the node's
// static value. Static transforms of the node's parents are composed in front (their scale is
// ignored, with a warning when it is not 1; so is the node's own scale and any animation of its
// parents). FileError for files tinygltf cannot load, a missing animation or node, an animation
// that neither rotates nor translates the node, bad accessors and non-finite keys.
PoseTrackFile read_pose_track_gltf(const std::filesystem::path& path,
                                   const PoseTrackReadOptions& options = {});

// True for the extensions read_pose_track knows.
bool is_pose_track_file(const std::filesystem::path& path);

// Writes the track atomically as JSON or CSV (by extension: .json or .csv), floats with nine
// significant digits so a read gives back the same floats. FileError for other extensions, a
// track that fails repair_pose_track's checks, or I/O errors.
void write_pose_track(const std::filesystem::path& path, const PoseTrackData& track);

}  // namespace ss::anim
