#pragma once
// Where the studio finds its resources (shaders, fonts, icons): next to the binary in a build tree,
// or in ../share/strand-studio/ when installed. STRAND_STUDIO_RESOURCES overrides both.
#include <filesystem>

namespace ss {

// The resources folder; throws std::runtime_error listing the places searched when none exists.
std::filesystem::path resource_dir();
std::filesystem::path executable_path();
// The strand-studio-poisson helper (docs/poisson.md): STRAND_STUDIO_POISSON when set, else the
// first that exists of next to the binary and one folder up (the build tree, for the tests),
// else the path next to the binary (whose absence the scan then reports).
std::filesystem::path poisson_helper_path();

}  // namespace ss
