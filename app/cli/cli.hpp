#pragma once
// The strand-studio command line: `strand-studio [SUBCOMMAND] [OPTIONS]`.
#include "app/cli/subcommand.hpp"

#include <string>
#include <vector>

namespace ss::cli {

// Every subcommand, in the order the top-level help lists them.
const std::vector<Subcommand>& subcommands();

// Runs the command line (argv without the program name); returns the process exit code.
int run(const std::vector<std::string>& args);

}  // namespace ss::cli
