// Pose tracks as `simulate --track FILE` reads them: JSON, CSV or glTF (SS_FUZZ_EXT=json, csv,
// gltf; a glTF input that starts with the GLB magic is written as .glb).
#include "core/anim/pose_track_io.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstring>

namespace {
const std::string kExt = SS_FUZZ_STRING(SS_FUZZ_EXT);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string name = "input." + kExt;
  if (kExt == "gltf" && size >= 4 && std::memcmp(data, "glTF", 4) == 0) name = "input.glb";
  const auto path = ss::fuzz::write_input(name, {data, size});
  ss::fuzz::expect_clean([&] {
    const ss::anim::PoseTrackFile file = ss::anim::read_pose_track(path);
    for (const std::string& w : file.warnings) ss::fuzz::check_line(w, "a warning");
    if (file.track.rotations.size() != file.track.translations.size())
      ss::fuzz::fail("rotations and translations disagree in number");
  });
  return 0;
}
