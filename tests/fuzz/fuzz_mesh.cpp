// The mesh readers behind File > Import and the capture's head.obj: read_mesh_file for the
// format given by SS_FUZZ_EXT (ply with its optional labels, obj, stl).
#include "core/io/mesh_file.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {
const std::string kName = std::string("input.") + SS_FUZZ_STRING(SS_FUZZ_EXT);
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = ss::fuzz::write_input(kName, {data, size});
  ss::fuzz::expect_clean([&] {
    const ss::MeshData mesh = ss::read_mesh_file(path);
    if (!mesh.labels.empty() && mesh.labels.size() != mesh.mesh.n_vertices())
      ss::fuzz::fail("labels disagree with the vertex count");
  });
  return 0;
}
