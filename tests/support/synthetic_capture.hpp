#pragma once
// A synthetic capture folder (docs/capture-folder.md) for tests, written afresh.
#include "core/synthetic/synth_capture.hpp"

#include <filesystem>

namespace ss::test {

// Writes `views` views of width x height with `strands` strands and the seed into `dir`
// (emptied first) and returns it.
inline std::filesystem::path write_test_capture(const std::filesystem::path& dir, int views,
                                                int width, int height, std::size_t strands,
                                                std::uint64_t seed = 1) {
  std::filesystem::remove_all(dir);
  synthetic::SynthCaptureOptions o;
  o.out = dir;
  o.views = views;
  o.width = width;
  o.height = height;
  o.strands = strands;
  o.seed = seed;
  synthetic::write_synthetic_capture(o);
  return dir;
}

}  // namespace ss::test
