#include "support/test_paths.hpp"

#include <gtest/gtest.h>

namespace ss::test {

std::filesystem::path output_dir(const std::string& test_name) {
  std::filesystem::path dir = std::filesystem::path(SS_TEST_OUTPUT_DIR) / test_name;
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path own_output_dir(const std::string& test_name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = output_dir(test_name) / (info ? info->name() : "outside-a-test");
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path fresh_output_dir(const std::string& test_name, const std::string& name) {
  const std::filesystem::path dir = output_dir(test_name) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::filesystem::path absent_output_path(const std::string& test_name, const std::string& name) {
  const std::filesystem::path path = output_dir(test_name) / name;
  std::filesystem::remove_all(path);
  return path;
}

std::filesystem::path golden_dir() {
  return SS_GOLDEN_DIR;
}
std::filesystem::path thirdparty_dir() {
  return std::filesystem::path(SS_SHARED_DIR) / "thirdparty";
}
std::filesystem::path studio_binary() {
  return SS_STUDIO_BINARY;
}

}  // namespace ss::test

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace ss::test {

CommandResult run_command(const std::string& command_line) {
  CommandResult result;
  FILE* pipe = popen((command_line + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

std::string shell_quote(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

int line_count(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace ss::test
