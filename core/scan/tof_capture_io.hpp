#pragma once
// TOF capture folders (docs/scan-format.md): a capture.json naming the views, per view its
// intrinsics.json and frames as 16-bit PNGs (depth in millimetres, 0 = no return; amplitude
// scaled by 65535), and optionally the simulator's truth (truth/surface.ply with labels and
// truth/poses.json).
#include "core/scan/tof_capture.hpp"

#include <filesystem>
#include <string>

namespace ss::scan {

// Name and version written to capture.json and required by load_tof_capture.
inline constexpr const char* kTofCaptureFormat = "strand-studio-tof";
inline constexpr int kTofCaptureVersion = 1;

// Writes `capture` to `dir` (created when missing). Depth is rounded to whole millimetres (so
// it round-trips to within 0.5 mm), amplitude to 1/65535. Frame files of earlier captures in a
// view folder are removed first; capture.json is written last, so an interrupted write leaves no
// loadable capture. Throws FileError naming the file for captures it cannot represent (no views,
// empty or duplicate view names or names that are not plain folder names, bad intrinsics, a
// frame whose images disagree with them, depth that is negative, non-finite or above 65.535 m,
// amplitude outside [0, 1]) and for I/O errors.
void write_tof_capture(const TofCapture& capture, const std::filesystem::path& dir);

// Reads a capture folder. Frames of a view are depth_NNNN.png / amplitude_NNNN.png from 0000 on:
// as many as capture.json lists for the view, or, when it lists none, every consecutive pair
// found (a gap is an error). The truth is read when DIR/truth exists. Throws FileError naming
// the file (and file:line or file@offset where known) for: a missing folder or capture.json,
// malformed JSON, a wrong format or version, no views, missing or malformed intrinsics.json
// (missing keys, non-numbers, NaN, sizes below 1 or above the PNG limit, focal lengths <= 0,
// negative or non-finite principal points), missing frames, depth that is not 16-bit grey,
// amplitude that is not grey, depth and amplitude of different sizes, images whose size differs
// from the intrinsics, and truth files that are missing, malformed or disagree with the views.
TofCapture load_tof_capture(const std::filesystem::path& dir);

// "depth_0007.png" for (depth, 7); `kind` is "depth" or "amplitude".
std::string tof_frame_file_name(const std::string& kind, int frame);

}  // namespace ss::scan
