#pragma once
// A complete synthetic capture folder (docs/capture-folder.md): the demo head and hairstyle
// rendered by render_capture from cameras spread over the upper part of a sphere, with hair and
// body masks, COLMAP cameras, the ground-truth strands and the head mesh. Metres, y up.
#include "core/jobs/job_progress.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/synthetic/capture_render.hpp"
#include "core/synthetic/hairstyle.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <numbers>
#include <string>

namespace ss::synthetic {

// `views` PINHOLE cameras looking at `target` from a Fibonacci spiral of directions over the part
// of the sphere above height `lowest` (the sine of the lowest elevation; -0.5 keeps the upper
// three quarters of the sphere by area), first camera nearest the top, successive cameras turning
// by the golden angle. The distance makes a sphere of `radius` metres around the target span
// `fill` of the smaller image side; `fov` is the field of view across that side (radians), pixels
// are square and the principal point is the image centre. No roll: image y points down world -y
// as far as the view allows. Names are "view_000.png", ... (more digits beyond 1000 views), the
// COLMAP image names of the files. Deterministic. Throws std::invalid_argument for views outside
// [1, 10000], sizes outside [1, 16384], non-finite values, radius <= 0, fov outside (0, pi),
// fill outside (0, 1] or lowest outside [-1, 1).
CameraRigData make_capture_cameras(int views, int width, int height, const Eigen::Vector3d& target,
                                   double radius, double fov, double fill = 0.7,
                                   double lowest = -0.5);

struct SynthCaptureOptions {
  std::filesystem::path out;  // the capture folder; created if missing, files in it replaced
  int views = 32;
  int width = 1024, height = 1024;
  HairPreset style = HairPreset::Straight;
  std::uint64_t seed = 1;                    // head shape, hairstyle and per-strand shading
  std::size_t strands = 0;                   // strand count; 0 keeps the preset's 10,000
  double fov = 38 * std::numbers::pi / 180;  // across the smaller image side, radians
  double fill = 0.7;                         // share of the smaller side the head and hair span
  double lowest = -0.5;                      // see make_capture_cameras
  CaptureRenderOptions render;               // shading and sampling; its seed is replaced by `seed`
  // The folder's frame, as other tools write theirs: "m", "cm" or "mm", and 'y' or 'z' up.
  // Cameras, strands.hair and head.obj are written in it and capture.json states it.
  std::string units = "m";
  char up = 'y';
  // Body masks of the whole person, hair included (Neural Haircut's mask/), instead of the
  // head and bust alone.
  bool person_masks = false;
  // Optional: receives the fraction done and a status line, and its cancel request stops the
  // capture before the next view.
  JobProgress* progress = nullptr;
  // Optional: called after each step with the fraction done and a status line, one call at a
  // time (from worker threads).
  std::function<void(double fraction, const std::string& status)> on_progress;
};

struct SynthCaptureResult {
  // The cameras as written; image_path and mask_path point at the view's image and hair mask.
  CameraRigData rig;
  std::size_t strands = 0, points = 0;  // of strands.hair
  int views_written = 0;
  bool cancelled = false;  // stopped on request: images are missing and capture.json is not written
  double seconds = 0;      // wall time
};

// Writes the capture folder of docs/capture-folder.md into options.out:
//   images/view_NNN.png      8-bit sRGB renders (render_capture)
//   masks/hair/view_NNN.png  255 where hair is the front surface, else 0
//   masks/body/view_NNN.png  255 where the head and bust mesh covers the pixel, else 0
//   sparse/0/{cameras,images,points3D}.txt  COLMAP text model (no points)
//   strands.hair  the ground-truth hairstyle, metres, y up
//   head.obj      the head and bust mesh, metres, y up (OBJ: no labels)
//   head_truth.ply  the same with its true region labels, metres and y up whatever `units` and
//                 `up` say (the frame a capture is read into), for measuring a found head
//   capture.json  format, version, units, up, source, style, seed, views, size (written last)
// The head is make_head_bust with the seed, the hair grow_hairstyle(hair_params(style)) with the
// seed (and the strand count), exactly as build_demo_scene builds them. The cameras look at the
// centre of the box around the head (scalp and face vertices) and the hair, and `fill` applies to
// the sphere around it through the farthest of those points. Views render in parallel; every
// file is written atomically and is the same for any thread count. Throws std::invalid_argument
// for bad options (also units or up outside the lists above) and FileError when a file or folder
// cannot be written.
SynthCaptureResult write_synthetic_capture(const SynthCaptureOptions& options);

}  // namespace ss::synthetic
