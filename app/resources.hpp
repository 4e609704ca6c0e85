#pragma once
// Where the studio finds its resources (shaders, fonts, icons): next to the binary in a build tree,
// or in ../share/strand-studio/ when installed. STRAND_STUDIO_RESOURCES overrides both.
#include <filesystem>

namespace ss {

// The resources folder; throws std::runtime_error listing the places searched when none exists.
std::filesystem::path resource_dir();
std::filesystem::path executable_path();

}  // namespace ss
