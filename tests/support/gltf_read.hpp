#pragma once
// Reads a written GLB back with tinygltf for the export tests, failing the test when it cannot.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <string>

namespace ss::test {

inline tinygltf::Model load_glb(const std::filesystem::path& path) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.string())) << path << ": " << err;
  return model;
}

}  // namespace ss::test
