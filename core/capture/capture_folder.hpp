#pragma once
// The capture folder (docs/capture-folder.md): multi-view photographs with their cameras, hair
// and body masks, orientation maps and, for synthetic captures, the ground truth. Scanning finds
// and matches the files; nothing but the cameras and one image header is read.
#include "core/scene/camera_rig.hpp"
#include "core/scene/mesh.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace ss {

// The files of one view; empty paths where the folder has none.
struct CaptureViewFiles {
  std::string name;  // file stem shared by every file of the view
  std::filesystem::path image, hair_mask, body_mask, orientation, variance;
};

struct CaptureFolder {
  std::filesystem::path root;
  // One camera per view, in metres and y up (capture.json's units and up applied), with
  // image_path and mask_path (the hair mask) filled in where the files exist.
  CameraRigData rig;
  std::vector<CaptureViewFiles> views;  // parallel to rig.cameras
  std::filesystem::path camera_source;  // the COLMAP model folder or the .npz read
  std::filesystem::path ground_truth;   // strands.hair, when present
  std::filesystem::path head_mesh;      // head.obj, when present
  double scale = 1.0;                   // capture units to metres
  char up = 'y';                        // the capture's up axis
  // Problems that leave a view without a file but do not stop the capture from opening, one
  // line each, naming the file: images without a camera, non-image files, masks matching no view.
  std::vector<std::string> problems;
};

// Scans `dir`. Cameras come from sparse/0/ (or sparse/), COLMAP text or binary, else from
// cameras.npz / cameras_sphere.npz (world space; images matched by sorted file name). Accepts
// Neural Haircut's folder names (image/, hair_mask/, mask/, orientation_maps/). Throws FileError
// naming the file when `dir` is not a folder, has no images folder, no camera source, an
// unreadable camera source or capture.json, or cameras none of whose images exist.
CaptureFolder scan_capture_folder(const std::filesystem::path& dir);

// Brings a rig from capture units and axes to metres and y up: positions scale by `scale`,
// z-up worlds rotate by (x, y, z) -> (x, z, -y), as strands do in core/io/strand_file.hpp.
void convert_rig_to_metres_y_up(CameraRigData& rig, double scale, char up);

// The folder's head.obj in metres and y up (the capture's scale and up axis applied, normals
// recomputed, source_path set). Throws FileError when the folder has none or it cannot be read.
MeshData read_capture_head(const CaptureFolder& folder);

// True for the extensions of photographs and masks the studio reads (png, jpg, jpeg, tif, tiff,
// bmp; any case).
bool is_image_file(const std::filesystem::path& path);

}  // namespace ss
