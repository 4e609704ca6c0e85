// A time-of-flight capture folder (`scan --capture DIR`): the input holds capture.json, the view's
// intrinsics.json and its first depth and amplitude frames (16-bit PNG), separated by
// kPartMarker. The view folder is view_00; files the input leaves out are absent.
#include "core/scan/tof_capture_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {
const char* const kFiles[] = {"capture/capture.json", "capture/view_00/intrinsics.json",
                              "capture/view_00/depth_0000.png",
                              "capture/view_00/amplitude_0000.png"};
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = ss::fuzz::split_parts({data, size}, 4);
  for (std::size_t i = 0; i < 4; ++i) {
    if (i < parts.size())
      ss::fuzz::write_input(kFiles[i], parts[i]);
    else
      ss::fuzz::remove_input(kFiles[i]);
  }
  ss::fuzz::expect_clean([&] {
    const ss::scan::TofCapture capture =
        ss::scan::load_tof_capture(ss::fuzz::scratch_dir() / "capture");
    for (const auto& view : capture.views) {
      const std::size_t pixels = static_cast<std::size_t>(view.intrinsics.width) *
                                 static_cast<std::size_t>(view.intrinsics.height);
      for (const auto& frame : view.frames)
        if (frame.depth_m.size() != pixels || frame.amplitude.size() != pixels)
          ss::fuzz::fail("a frame disagrees with the view's intrinsics");
    }
  });
  return 0;
}
