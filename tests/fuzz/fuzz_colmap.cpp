// A COLMAP sparse model folder, text (SS_FUZZ_EXT=txt) or binary (bin): the input holds
// cameras, images and points3D separated by kPartMarker; a file the input leaves out is absent.
#include "core/io/colmap_model.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {
const std::string kExt = std::string(".") + SS_FUZZ_STRING(SS_FUZZ_EXT);
const char* const kFiles[] = {"cameras", "images", "points3D"};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = ss::fuzz::split_parts({data, size}, 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::string name = std::string("model/") + kFiles[i] + kExt;
    if (i < parts.size())
      ss::fuzz::write_input(name, parts[i]);
    else
      ss::fuzz::remove_input(name);
  }
  ss::fuzz::expect_clean([&] {
    const ss::ColmapModel model = ss::read_colmap_model(ss::fuzz::scratch_dir() / "model");
    if (static_cast<std::size_t>(model.points.rows()) != model.colors.size())
      ss::fuzz::fail("points and colours disagree in number");
  });
  return 0;
}
