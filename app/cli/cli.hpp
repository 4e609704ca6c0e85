#pragma once
// The strand-studio command line: `strand-studio [SUBCOMMAND] [OPTIONS]`.
#include <string>
#include <vector>

namespace ss::cli {

// Runs the command line (argv without the program name); returns the process exit code.
int run(const std::vector<std::string>& args);

}  // namespace ss::cli
