#pragma once
// What every fuzz target shares: the readers take paths, so each input is written to a scratch
// folder of the process first; an input can hold several files (a COLMAP model, a time-of-flight
// capture) separated by kPartMarker; and every failure a reader reports must be a FileError whose
// text a user can act on (expect_clean). Anything else aborts, so libFuzzer records the input.
#include "core/io/file_error.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

// The file extension a target was built for (SS_FUZZ_EXT=hair gives "hair").
#define SS_FUZZ_STRING2(x) #x
#define SS_FUZZ_STRING(x) SS_FUZZ_STRING2(x)

namespace ss::fuzz {

using Bytes = std::span<const std::uint8_t>;

// Between the files of a several-file input. The dictionaries of those targets hold it, so
// mutations keep the structure.
inline constexpr std::string_view kPartMarker = "\n--ss-fuzz-part--\n";

// Longest message a reader may give, without the file name and location.
inline constexpr std::size_t kMaxMessageBytes = 200;

// A folder of this process in the temporary directory: made on first use, removed at exit.
const std::filesystem::path& scratch_dir();

// Writes `bytes` to scratch_dir() / relative (parent folders made) and returns the path.
std::filesystem::path write_input(const std::filesystem::path& relative, Bytes bytes);

// Removes scratch_dir() / relative when it exists (a file the input leaves out).
void remove_input(const std::filesystem::path& relative);

// The input cut at each kPartMarker: at most `parts` pieces (the last keeps any further
// markers). Fewer markers give fewer pieces.
std::vector<Bytes> split_parts(Bytes input, std::size_t parts);

// Joins files into one input, the inverse of split_parts (for the seed corpora).
std::vector<std::uint8_t> join_parts(const std::vector<std::vector<std::uint8_t>>& parts);

// Aborts with `what` on stderr.
[[noreturn]] void fail(const std::string& what);

// Checks the rules of a reader's message: what() starts with a path inside scratch_dir(); the
// message itself is one line of at most kMaxMessageBytes printable ASCII bytes.
void check_file_error(const FileError& e);

// One line of printable ASCII (notes and warnings a reader hands back).
void check_line(std::string_view text, std::string_view what);

// Runs read(): returning is fine, a FileError must pass check_file_error, and any other
// exception aborts naming its type and text.
void expect_clean_impl(void (*call)(void*), void* context);
template <class F>
void expect_clean(F&& read) {
  expect_clean_impl([](void* c) { (*static_cast<F*>(c))(); }, &read);
}

}  // namespace ss::fuzz
