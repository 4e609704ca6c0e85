#pragma once
// Paths the tests use, fixed at configure time.
#include <filesystem>
#include <string>

namespace ss::test {

// Directory for files a test writes (actual/expected/diff images, temporary projects).
std::filesystem::path output_dir(const std::string& test_name);
// output_dir(test_name) / the running GoogleTest test's name: ctest runs each test in its own
// process, several at once, so files a test rewrites must not be shared with its neighbours.
std::filesystem::path own_output_dir(const std::string& test_name);
// output_dir(test_name) / name, emptied (created if missing): a folder a test fills afresh.
std::filesystem::path fresh_output_dir(const std::string& test_name, const std::string& name);
// output_dir(test_name) / name with nothing there: for a command that must create it itself (or,
// on bad input, must not).
std::filesystem::path absent_output_path(const std::string& test_name, const std::string& name);
// tests/golden in the source tree.
std::filesystem::path golden_dir();
// ../shared/thirdparty next to the project, when it exists (tests must skip without it).
std::filesystem::path thirdparty_dir();
// The built strand-studio executable.
std::filesystem::path studio_binary();

}  // namespace ss::test

namespace ss::test {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs a shell command line and captures its output.
CommandResult run_command(const std::string& command_line);
// The command line quoted for the shell.
std::string shell_quote(const std::string& text);
// Lines in a command's output (newline characters).
int line_count(const std::string& text);

}  // namespace ss::test
