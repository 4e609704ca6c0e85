#pragma once
// A ring of pinhole cameras around a target, as a capture rig for the demo scene.
#include "core/scene/camera_rig.hpp"

#include <Eigen/Core>

namespace ss::synthetic {

// `count` PINHOLE cameras evenly spaced on a horizontal circle of `radius` metres around `target`,
// raised by `elevation` metres, each looking at `target` with the image's y axis pointing down
// the world's -y as far as the view allows (no roll). Camera i sits at azimuth 2 pi i / count
// from +z (cam_00 faces the front of the head), counter-clockwise seen from above. Images are
// width x height pixels with horizontal field of view fov_x radians, square pixels, principal
// point at the image centre. COLMAP convention: world-to-camera rotation/translation, +z forward.
// Names are "cam_00", "cam_01", ... (more digits past 100); no image paths. Throws
// std::invalid_argument for count < 1, non-positive sizes, radius or fov_x outside (0, pi).
CameraRigData make_camera_ring(int count = 16, double radius = 1.0, double elevation = 0.1,
                               Eigen::Vector3d target = {0, -0.05, 0}, int width = 640,
                               int height = 480, double fov_x = 0.7);

}  // namespace ss::synthetic
