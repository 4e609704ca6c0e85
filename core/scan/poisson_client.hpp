#pragma once
// Screened Poisson surface reconstruction (seed 002 §7: the refined views to one closed mesh) by
// the strand-studio-poisson helper process, which runs Open3D's implementation of Kazhdan and
// Hoppe's method. Open3D stays out of the studio's address space (its shared library brings its
// own Dear ImGui and GL); the two exchange files, see docs/poisson.md.
#include "core/scene/mesh.hpp"

#include <Eigen/Core>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace ss::scan {

struct PoissonOptions {
  std::filesystem::path helper;  // the strand-studio-poisson executable
  int depth = 8;                 // octree depth, 1..12: at most a 2^depth grid over the points
  int threads = 1;               // helper threads, >= 1, or -1 for all cores; OpenMP threads
                                 // on a busy machine cost more than they save (docs/poisson.md)
  float scale = 1.1f;            // reconstruction cube / bounding cube of the points, >= 1
  bool linear_fit = false;       // place iso-vertices by linear interpolation
};

// Thrown by poisson_reconstruct when its cancel flag was set; the helper has been killed.
struct PoissonCancelled : std::runtime_error {
  PoissonCancelled() : std::runtime_error("poisson reconstruction cancelled") {}
};

// The closed surface through oriented `points` (metres, any frame; normals point out of the
// surface, any length but zero), in the same frame, without labels. Writes a temporary point
// file, runs the helper on it without a shell, polls it every few milliseconds so that setting
// `*cancel` kills it (then throws PoissonCancelled), reads its mesh and removes the temporary
// files. Throws std::invalid_argument for empty or mismatched inputs, non-finite values, zero
// normals or options out of range; std::runtime_error naming the helper when it is missing or
// not executable, exits with an error (its message included), dies, or writes a mesh that
// cannot be read or is empty.
MeshData poisson_reconstruct(const std::vector<Eigen::Vector3f>& points,
                             const std::vector<Eigen::Vector3f>& normals,
                             const PoissonOptions& options,
                             const std::atomic<bool>* cancel = nullptr);

// Writes the helper's input file: char[8] "SSPOINT1", u64 count, then per point float32 x, y, z,
// nx, ny, nz, little endian. Throws std::invalid_argument as poisson_reconstruct for bad points,
// FileError when the file cannot be written.
void write_poisson_points(const std::filesystem::path& path,
                          const std::vector<Eigen::Vector3f>& points,
                          const std::vector<Eigen::Vector3f>& normals);

// Gives every vertex of `mesh` the label (RegionLabel value, e.g. Hair or Body) of the input point
// nearest to it, so the reconstructed surface knows which part is hair. Ties go to the lower
// point index. Throws std::invalid_argument for no points, sizes that differ, non-finite points
// or labels that are no RegionLabel.
void transfer_labels(MeshData& mesh, const std::vector<Eigen::Vector3f>& points,
                     const std::vector<std::uint8_t>& labels);

}  // namespace ss::scan
