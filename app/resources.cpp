#include "app/resources.hpp"

#include <cstdlib>
#include <stdexcept>
#include <system_error>

namespace ss {

std::filesystem::path executable_path() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : p;
}

std::filesystem::path poisson_helper_path() {
  if (const char* env = std::getenv("STRAND_STUDIO_POISSON"); env && *env) return env;
  const auto exe_dir = executable_path().parent_path();
  std::error_code ec;
  for (const auto& c :
       {exe_dir / "strand-studio-poisson", exe_dir.parent_path() / "strand-studio-poisson"})
    if (std::filesystem::is_regular_file(c, ec)) return c;
  return exe_dir / "strand-studio-poisson";
}

std::filesystem::path resource_dir() {
  std::error_code ec;
  auto usable = [&](const std::filesystem::path& dir) {
    return std::filesystem::is_regular_file(dir / "shaders" / "mesh.vert", ec);
  };
  if (const char* env = std::getenv("STRAND_STUDIO_RESOURCES"); env && *env) {
    if (usable(env)) return env;
    throw std::runtime_error(std::string("STRAND_STUDIO_RESOURCES=") + env +
                             ": no shaders/mesh.vert there");
  }
  const auto exe_dir = executable_path().parent_path();
  const std::filesystem::path candidates[] = {
      exe_dir / "resources", exe_dir.parent_path() / "resources",
      exe_dir.parent_path() / "share" / "strand-studio" / "resources"};
  std::string searched;
  for (const auto& c : candidates) {
    if (usable(c)) return c;
    searched.append(" ").append(c.string());
  }
  throw std::runtime_error("resources not found; searched:" + searched);
}

}  // namespace ss
