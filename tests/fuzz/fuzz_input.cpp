#include "tests/fuzz/fuzz_input.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <typeinfo>

namespace ss::fuzz {

namespace fs = std::filesystem;

namespace {

void remove_scratch() {
  std::error_code ec;
  fs::remove_all(scratch_dir(), ec);
}

}  // namespace

const fs::path& scratch_dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("ss-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit(remove_scratch);
    return d;
  }();
  return dir;
}

fs::path write_input(const fs::path& relative, Bytes bytes) {
  const fs::path path = scratch_dir() / relative;
  if (relative.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
  if (!out) fail("cannot write the input to " + path.string());
  return path;
}

void remove_input(const fs::path& relative) {
  std::error_code ec;
  fs::remove(scratch_dir() / relative, ec);
}

std::vector<Bytes> split_parts(Bytes input, std::size_t parts) {
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  std::vector<Bytes> out;
  std::size_t start = 0;
  while (out.size() + 1 < parts) {
    const std::size_t at = text.find(kPartMarker, start);
    if (at == std::string_view::npos) break;
    out.push_back(input.subspan(start, at - start));
    start = at + kPartMarker.size();
  }
  out.push_back(input.subspan(start));
  return out;
}

std::vector<std::uint8_t> join_parts(const std::vector<std::vector<std::uint8_t>>& parts) {
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out.insert(out.end(), kPartMarker.begin(), kPartMarker.end());
    out.insert(out.end(), parts[i].begin(), parts[i].end());
  }
  return out;
}

void fail(const std::string& what) {
  std::fprintf(stderr, "ss-fuzz: %s\n", what.c_str());
  std::abort();
}

void check_line(std::string_view text, std::string_view what) {
  for (const char ch : text) {
    const auto b = static_cast<unsigned char>(ch);
    if (b < 0x20 || b > 0x7e)
      fail(std::string(what) + " holds a byte that is not printable ASCII (" + std::to_string(b) +
           "): " + std::string(text.substr(0, 300)));
  }
}

void check_file_error(const FileError& e) {
  const std::string what = e.what();
  const std::string dir = scratch_dir().string();
  if (what.compare(0, dir.size(), dir) != 0)
    fail("the message does not start with a file of the input: " + what.substr(0, 300));
  const std::string& message = e.message();
  if (message.empty()) fail("empty message: " + what);
  if (message.size() > kMaxMessageBytes)
    fail("message of " + std::to_string(message.size()) + " bytes: " + message.substr(0, 300));
  check_line(message, "the message");
}

void expect_clean_impl(void (*call)(void*), void* context) {
  try {
    call(context);
  } catch (const FileError& e) {
    check_file_error(e);
  } catch (const std::exception& e) {
    fail(std::string("an exception other than FileError escaped (") + typeid(e).name() +
         "): " + std::string(e.what()).substr(0, 300));
  } catch (...) {
    fail("an exception that is not a std::exception escaped");
  }
}

}  // namespace ss::fuzz
