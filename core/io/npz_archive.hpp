#pragma once
// NumPy arrays from .npy files and .npz archives (a ZIP of .npy files, entries stored or
// deflated, as numpy.savez and savez_compressed write them).
#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ss {

// An n-dimensional array converted to double; values in C (row-major) order whatever the
// file's order. 64-bit integers beyond 2^53 lose precision in the conversion.
struct NpyArray {
  std::vector<std::size_t> shape;  // empty for a 0-d (scalar) array
  std::vector<double> values;      // product(shape) values
};

// Every .npy entry of the .npz archive at `path`, keyed by its name without ".npy"; other
// entries are skipped. Reads the archive through its central directory (zip64 included).
// Supported arrays: .npy format versions 1, 2 and 3, dtypes '<f8', '<f4', '<i8', '<i4' and
// '|u1', C or Fortran order. Throws FileError naming the file, the entry and a byte offset for a
// malformed or truncated archive, sizes beyond the file, encrypted entries, compression methods
// other than stored and deflate, a CRC-32 mismatch, duplicate names, or an unsupported or
// malformed .npy entry.
std::map<std::string, NpyArray> read_npz(const std::filesystem::path& path);

// One .npy file, with the same support and checks as the entries of read_npz.
NpyArray read_npy(const std::filesystem::path& path);

}  // namespace ss
