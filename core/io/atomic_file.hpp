#pragma once
// Crash-safe whole-file writes and plain whole-file reads.
//
// A write goes to a temporary file next to the target (".<name>.tmp-<pid>-<random>"), which is
// fsynced, renamed over the target and followed by an fsync of the directory, so after a crash
// or power loss the target holds either the previous or the new content, never a mix. Temporaries
// left behind by a writer that died are removed by the next write to the same target.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <span>
#include <string>
#include <vector>

namespace ss {

// Writes through `write` into a temporary file in the same directory, fsyncs it, renames it over
// `path` and fsyncs the directory. On any failure (including an exception thrown by `write`) the
// temporary is removed, `path` is untouched and a FileError is thrown. An existing target keeps
// its permission bits; a symlink target is resolved and the file it points to is replaced.
void write_file_atomic(const std::filesystem::path& path,
                       const std::function<void(std::ostream&)>& write);
void write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

// The same write held open across calls, for a file made piece by piece (an animation written
// frame by frame): the constructor creates the temporary (FileError when it cannot), stream()
// writes into it, commit() fsyncs, closes and renames it over the path (FileError on failure,
// the temporary is then removed). Destroyed without commit(), it removes the temporary, so
// nothing appears at the path.
class AtomicFile {
 public:
  explicit AtomicFile(const std::filesystem::path& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream();
  // Appends `bytes`; FileError naming the path and `what` ("the BIN chunk") when it fails.
  void write(const void* data, std::size_t bytes, const std::string& what);
  // Overwrites bytes already written at `offset` (a header reserved at the start and known only
  // at the end); FileError naming the path and `what` when it fails.
  void write_at(std::uint64_t offset, const void* data, std::size_t bytes, const std::string& what);
  // Throws FileError naming the path when an earlier write failed or the file cannot be put in
  // place. Only the first call does anything.
  void commit();
  const std::filesystem::path& path() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// The whole content of a regular file; FileError if it is missing, not a regular file or
// cannot be read.
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

// Removes temporaries of write_file_atomic in `dir` whose writing process no longer runs.
// With a non-empty `target_name`, only temporaries for that file name are considered.
// Returns how many were removed; errors are ignored (cleanup is best effort).
std::size_t remove_stale_temporaries(const std::filesystem::path& dir,
                                     const std::string& target_name = {});

// True when `name` is a file name write_file_atomic uses for its temporaries.
bool is_atomic_temporary_name(const std::string& name);

}  // namespace ss
