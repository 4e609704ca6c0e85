#pragma once
// Cameras of NeuS / IDR datasets (cameras.npz, cameras_sphere.npz): per image i = 0..N-1 a
// projection world_mat_i = K [R | t] (4 x 4, only its top three rows are used) and optionally a
// scale_mat_i mapping the normalised object space (the unit sphere the methods reconstruct in)
// to the world: x_world = scale_mat_i * x_normalised. The format is described in
// docs/camera-formats.md.
#include "core/scene/camera_rig.hpp"

#include <Eigen/Core>

#include <filesystem>
#include <optional>

namespace ss {

// The space the imported poses live in.
enum class NeusSpace {
  Normalized,  // P * scale_mat, as NeuS trains: the object inside the unit sphere
  World,       // P alone: the calibration's own world (DTU: millimetres)
};

// Reads a NeuS/IDR cameras.npz into PINHOLE cameras of `width` x `height` pixels (the file does
// not store the image size). Each projection is split into K, R, t by decompose_projection; the
// skew K(0,1) is dropped. NeuS casts rays through integer pixel coordinates (pixel centres at
// integers, as OpenCV), while ss::Camera measures the principal point from the pixel corner
// (COLMAP), so cx = K(0,2) + 0.5 and cy = K(1,2) + 0.5: Camera::project gives P's pixel plus
// half a pixel. With `images_dir`, image_path of camera i is the i-th image file of that folder in
// byte-wise name order (png, jpg, jpeg, bmp, tif, tiff, exr), and their count must equal the
// camera count; camera names are those file names, else "camera_<i>". Throws FileError for an
// unreadable archive, missing or non-consecutive world_mat_i, scale_mat_i present for only some
// images, wrong shapes, non-finite or singular matrices, non-positive focal lengths or image
// size, or an image count that does not match.
CameraRigData read_neus_cameras(const std::filesystem::path& npz, int width, int height,
                                const std::filesystem::path& images_dir = {},
                                NeusSpace space = NeusSpace::Normalized);

struct ProjectionParts {
  Eigen::Matrix3d K;  // upper triangular, positive diagonal, K(2,2) = 1
  Eigen::Matrix3d R;  // proper rotation (det +1), world-to-camera
  Eigen::Vector3d t;  // world-to-camera translation: x_cam = R x + t
};

// Splits a 3 x 4 projection P (any non-zero scale, either sign) into P ~ K [R | t] by an RQ
// decomposition of its left 3 x 3 block, as cv2.decomposeProjectionMatrix does, but with K's
// diagonal made positive and R a proper rotation; P and -P give the same result, and a point x
// is in front of the camera when (R x + t).z > 0. nullopt when P is not finite or its left block
// is singular.
std::optional<ProjectionParts> decompose_projection(const Eigen::Matrix<double, 3, 4>& P);

}  // namespace ss
