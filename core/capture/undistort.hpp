#pragma once
// Lens undistortion of COLMAP cameras through OpenCV. COLMAP measures the principal point from the
// top-left pixel corner (pixel centres at i + 0.5) while OpenCV puts pixel centres at integers;
// the conversion happens here and nowhere else.
#include "core/io/png_image.hpp"
#include "core/scene/camera_rig.hpp"

#include <Eigen/Core>

#include <vector>

namespace ss {

// True when the camera's model has distortion coefficients and any of them is non-zero.
bool has_distortion(const Camera& camera);

// The ideal pinhole camera an undistorted image of `camera` is taken with: same size, focal
// lengths and principal point, pose and paths; model PINHOLE (SIMPLE_PINHOLE when the source
// model has one focal length), no distortion.
Camera undistorted_camera(const Camera& camera);

// Applies the camera model's distortion to normalised image coordinates (x/z, y/z), exactly as
// COLMAP does for SIMPLE_RADIAL (k), RADIAL (k1, k2) and OPENCV (k1, k2, p1, p2).
Eigen::Vector2d distort_normalized(const Camera& camera, const Eigen::Vector2d& normalized);

enum class ResampleFilter { Nearest, Linear };

// Resamples `image` (taken by `camera`, any channel count) into the image the undistorted camera
// would have taken: each output pixel reads the source at its distorted position, through
// cv::initUndistortRectifyMap + cv::remap. Linear for photographs, Nearest for masks and maps
// whose values must not mix. Pixels that map outside the source become 0. Returns the image
// unchanged when the camera has no distortion. Throws std::invalid_argument when the image size
// differs from the camera's.
Image8 undistort_image(const Camera& camera, const Image8& image,
                       ResampleFilter filter = ResampleFilter::Linear);

// The same for a single-channel float plane of the camera's size (variance, masks as 0..1).
std::vector<float> undistort_plane(const Camera& camera, const std::vector<float>& plane,
                                   ResampleFilter filter = ResampleFilter::Linear);

}  // namespace ss
