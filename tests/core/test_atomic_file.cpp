#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <numeric>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace ss {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

}  // namespace

TEST(FileError, FormatsLocation) {
  const FileError plain("/tmp/a.ssproj", "bad thing");
  EXPECT_STREQ(plain.what(), "/tmp/a.ssproj: bad thing");
  EXPECT_EQ(plain.path(), fs::path("/tmp/a.ssproj"));
  EXPECT_EQ(plain.message(), "bad thing");
  EXPECT_FALSE(plain.offset());
  const FileError at = FileError::at_offset("x.bin", 1234, "checksum mismatch");
  EXPECT_STREQ(at.what(), "x.bin@1234: checksum mismatch");
  EXPECT_EQ(at.offset().value(), 1234u);
  const FileError line = FileError::at_line("cameras.txt", 17, "expected 8 fields");
  EXPECT_STREQ(line.what(), "cameras.txt:17: expected 8 fields");
  EXPECT_EQ(line.line().value(), 17u);
}

TEST(AtomicFile, WritesAndReadsBack) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "basic");
  const fs::path path = dir / "a.bin";
  write_file_atomic(path, bytes_of("first version"));
  EXPECT_EQ(read_file_bytes(path), bytes_of("first version"));
  write_file_atomic(path, std::string("second"));
  EXPECT_EQ(read_file_bytes(path), bytes_of("second"));
  EXPECT_EQ(listing(dir), std::vector<std::string>{"a.bin"});
  write_file_atomic(path, std::vector<std::uint8_t>{});
  EXPECT_TRUE(read_file_bytes(path).empty());
}

TEST(AtomicFile, StreamsLargeAndSmallWrites) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "stream");
  std::vector<std::uint8_t> expected(3'000'000);
  std::iota(expected.begin(), expected.end(), std::uint8_t{0});
  write_file_atomic(dir / "big.bin", [&](std::ostream& out) {
    // Single bytes, small pieces and pieces larger than the stream's buffer, interleaved.
    const std::size_t steps[] = {1, 7, 100, 70000, 1, 300000, 3};
    std::size_t at = 0;
    for (std::size_t i = 0; at < expected.size(); ++i) {
      const std::size_t n = std::min(steps[i % std::size(steps)], expected.size() - at);
      if (n == 1)
        out.put(static_cast<char>(expected[at]));
      else
        out.write(reinterpret_cast<const char*>(expected.data() + at),
                  static_cast<std::streamsize>(n));
      at += n;
    }
  });
  EXPECT_EQ(read_file_bytes(dir / "big.bin"), expected);
}

TEST(AtomicFile, FailingWriterLeavesTargetUntouched) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "failing");
  const fs::path path = dir / "keep.txt";
  write_file_atomic(path, std::string("precious"));
  try {
    write_file_atomic(path, [](std::ostream& out) {
      out << std::string(200000, 'x');
      throw std::runtime_error("disk exploded");
    });
    ADD_FAILURE() << "no exception";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find("disk exploded"), std::string::npos);
  }
  EXPECT_EQ(read_file_bytes(path), bytes_of("precious"));
  EXPECT_EQ(listing(dir), std::vector<std::string>{"keep.txt"});

  // A FileError from the writer passes through unchanged.
  EXPECT_THROW(write_file_atomic(path, [](std::ostream&) { throw FileError("inner", "why"); }),
               FileError);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"keep.txt"});
}

TEST(AtomicFile, UnwritableTargetsThrow) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "unwritable");
  write_file_atomic(dir / "plain", std::string("x"));
  EXPECT_THROW(write_file_atomic(dir / "plain" / "child", std::string("y")), FileError);
  EXPECT_THROW(write_file_atomic(dir / "no" / "such" / "dir", std::string("y")), FileError);
  fs::create_directory(dir / "a_directory");
  EXPECT_THROW(write_file_atomic(dir / "a_directory", std::string("y")), FileError);
  EXPECT_TRUE(fs::is_directory(dir / "a_directory"));
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"a_directory", "plain"}));
  // procfs refuses new files even to root.
  if (::access("/proc/self", F_OK) == 0) {
    EXPECT_THROW(write_file_atomic("/proc/self/not_writable_here", std::string("y")), FileError);
  }
}

TEST(AtomicFile, KeepsPermissionsAndFollowsSymlinks) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "perms");
  const fs::path path = dir / "conf";
  write_file_atomic(path, std::string("a"));
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  write_file_atomic(path, std::string("b"));
  EXPECT_EQ(fs::status(path).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);

  fs::create_symlink("conf", dir / "link");
  write_file_atomic(dir / "link", std::string("through the link"));
  EXPECT_TRUE(fs::is_symlink(dir / "link"));
  EXPECT_EQ(read_file_bytes(path), bytes_of("through the link"));
}

TEST(AtomicFile, RemovesTemporariesOfDeadWritersOnly) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "stale");
  const pid_t dead = dead_pid();
  const std::string dead_tmp = ".data.bin.tmp-" + std::to_string(dead) + "-0123abcd";
  const std::string live_tmp = ".data.bin.tmp-" + std::to_string(::getppid()) + "-89abcdef";
  const std::string own_tmp = ".data.bin.tmp-" + std::to_string(::getpid()) + "-deadbeef";
  const std::string other_target = ".other.bin.tmp-" + std::to_string(dead) + "-00000000";
  const std::string not_ours = ".data.bin.tmp-notapid";
  for (const auto& n : {dead_tmp, live_tmp, own_tmp, other_target, not_ours})
    std::ofstream(dir / n) << "partial";
  EXPECT_TRUE(is_atomic_temporary_name(dead_tmp));
  EXPECT_FALSE(is_atomic_temporary_name(not_ours));
  EXPECT_FALSE(is_atomic_temporary_name("data.bin"));

  write_file_atomic(dir / "data.bin", std::string("new"));
  EXPECT_FALSE(fs::exists(dir / dead_tmp));
  EXPECT_TRUE(fs::exists(dir / live_tmp));
  EXPECT_TRUE(fs::exists(dir / own_tmp));
  EXPECT_TRUE(fs::exists(dir / other_target));  // another target's, left to its own writer
  EXPECT_TRUE(fs::exists(dir / not_ours));

  EXPECT_EQ(remove_stale_temporaries(dir), 1u);  // the other target's dead temporary
  EXPECT_FALSE(fs::exists(dir / other_target));
}

TEST(AtomicFile, ReadErrorsNameTheFile) {
  const fs::path dir = test::fresh_output_dir("atomic_file", "read");
  try {
    read_file_bytes(dir / "missing.bin");
    ADD_FAILURE() << "no exception";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.bin: cannot open"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(read_file_bytes(dir), FileError);
}

}  // namespace ss
