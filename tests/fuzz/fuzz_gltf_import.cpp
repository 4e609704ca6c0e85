// glTF import (File > Import, `convert`): read_gltf_geometry on a .glb (input with the GLB
// magic) or a .gltf with its buffers embedded.
#include "core/io/gltf_import.hpp"
#include "tests/fuzz/fuzz_input.hpp"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const auto path = ss::fuzz::write_input(glb ? "input.glb" : "input.gltf", {data, size});
  ss::fuzz::expect_clean([&] { (void)ss::read_gltf_geometry(path); });
  return 0;
}
