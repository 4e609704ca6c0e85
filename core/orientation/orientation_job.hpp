#pragma once
// The orientation job: photos read (with their hair masks), turned into orientation maps
// (orientation_map.hpp) and, when asked, written to disk (orientation_map_file.hpp), each failure
// reported and the batch going on. The orient command (photos of a folder) and the Capture
// workspace (the photos of a camera rig, undistorted) both run it.
//
// The three stages overlap: while photo k's map is computed (in parallel, on the calling
// thread's TBB arena), photo k+1 is read on a thread of its own and photo k-1's outputs are
// written on another, so a batch costs about the sum of its map times when reading and writing
// take less. Maps are exactly those of compute_orientation_map.
#include "core/io/image_file.hpp"
#include "core/jobs/job_progress.hpp"
#include "core/orientation/orientation_map.hpp"
#include "core/scene/camera_rig.hpp"
#include "core/scene/image_layer.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace ss {

// Where a photo's map is written; an empty path is not written.
struct OrientationOutputs {
  std::filesystem::path orientation_png;  // write_orientation_png
  std::filesystem::path variance_tiff;    // write_variance_tiff
  std::filesystem::path preview_png;      // write_orientation_preview
};

// One photo of the batch.
struct OrientationPhoto {
  std::filesystem::path image;
  // The hair mask (value > 127 = hair, same size as the photo): a file, or one in memory; with
  // neither every pixel is computed.
  std::filesystem::path mask_file;
  std::shared_ptr<const MaskImage> mask;
  // When set, the photo must have the camera's size and, if its lens distorts, is undistorted
  // first: maps then live in the ideal pinhole image, as masks and projections do.
  std::shared_ptr<const Camera> camera;
  OrientationOutputs outputs;  // none by default: the map is only returned
};

struct OrientationJobOptions {
  int threads = 0;  // worker threads of each map, 0 = all cores
  // false: each map is freed once written and reported, so a long batch holds only the few
  // photos in flight; results then carry everything but the map.
  bool keep_maps = true;
};

struct OrientationPhotoResult {
  OrientationMap map;  // empty when the photo failed, or once written unless keep_maps
  bool masked = false;
  double seconds = 0;  // spent on this photo: reading, computing and writing, seconds
  std::string error;   // why the photo failed (naming the file), empty when it did not
};

// What the job has done so far. Both members may be empty.
struct OrientationJobEvents {
  // Photo `index` is `fraction` done, [0, 1] (0 when it starts); called from the calling thread.
  std::function<void(std::size_t index, double fraction)> on_progress;
  // Photo `index` is finished (its outputs written), or failed; called in photo order from the
  // job's writing thread, concurrently with on_progress of later photos. An exception thrown
  // here stops the job and is rethrown by run_orientation_job.
  std::function<void(std::size_t index, const OrientationPhotoResult& result)> on_photo;
};

// The map of one photo; throws FileError naming the photo or mask that cannot be read or has the
// wrong size, and OrientationCancelled when `progress` returns false.
OrientationMap photo_orientation_map(const OrientationPhoto& photo,
                                     const OrientationJobOptions& options,
                                     const std::function<bool(double)>& progress = {});

// Writes `map` to the files named in `outputs`, all at once; on any failure removes those it
// wrote and throws the first FileError (orientation, variance, preview order), so a photo has all
// its new outputs or none.
void write_orientation_outputs(const OrientationOutputs& outputs, const OrientationMap& map);

// Maps of every photo in order, read ahead and written behind (see above). `progress` (may be
// null) gets the fraction of the batch and the photo's file name as status; cancelling throws
// JobCancelled once the stages have stopped (outputs already written stay, none is half
// written). A photo that cannot be read or written gets its error and the batch goes on.
// Returns one result per photo.
std::vector<OrientationPhotoResult> run_orientation_job(const std::vector<OrientationPhoto>& photos,
                                                        const OrientationJobOptions& options,
                                                        JobProgress* progress = nullptr,
                                                        const OrientationJobEvents& events = {});

// The photos of `rig`'s cameras that name one, with hair_masks[i] (scene layers, > 0.5 = hair;
// null or of another size: none) as camera i's mask. The camera index of photo k is in
// `camera_of[k]` when given.
std::vector<OrientationPhoto> rig_orientation_photos(
    const CameraRigData& rig, const std::vector<std::shared_ptr<const ImageLayerData>>& hair_masks,
    std::vector<int>* camera_of = nullptr);

// A map as the scene's two layers of camera `camera_index`: orientation (radians, bin b = b
// degrees) and variance (rad^2).
std::pair<ImageLayerData, ImageLayerData> orientation_layers(const OrientationMap& map,
                                                             int camera_index,
                                                             const std::string& source_path);

}  // namespace ss
