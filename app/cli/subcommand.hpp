#pragma once
// One subcommand of strand-studio, declared once: name, summary, usage, options, and how its
// words become the job's options and run. run_subcommand parses the words, answers --help and
// reports usage errors the same way for every subcommand.
#include "app/cli/args.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace ss::cli {

// A failure with its own exit code. A regression check keeps 1 for "the pictures differ" and
// reports every failure (an unreadable golden, sizes that differ, a render that failed) as 2.
class CommandFailure : public std::runtime_error {
 public:
  CommandFailure(int exit_code, const std::string& message)
      : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const { return exit_code_; }

 private:
  int exit_code_;
};

struct Subcommand {
  std::string name, summary, usage;
  std::vector<OptionSpec> options;  // --help is appended by make_subcommand
  std::size_t max_positional = 0;   // positional words accepted (IN OUT ...)
  // Turns the parsed words into the job's options and runs it; throws UsageError for bad words
  // (exit 2) and anything else for failures (exit 1), or returns the exit code itself.
  std::function<int(const Args&)> run;
};

// A subcommand whose words are parsed into `Options` by `parse` (UsageError on bad words) and
// run by `run`, which returns the exit code.
template <class Options>
Subcommand make_subcommand(std::string name, std::string summary, std::string usage,
                           std::vector<OptionSpec> options, std::size_t max_positional,
                           std::function<Options(const Args&)> parse,
                           std::function<int(const Options&)> run) {
  options.push_back({"help", "", "show this help"});
  return {std::move(name),
          std::move(summary),
          std::move(usage),
          std::move(options),
          max_positional,
          [parse = std::move(parse), run = std::move(run)](const Args& args) {
            return run(parse(args));
          }};
}

// The usage line, summary and options of a subcommand, as --help prints them.
std::string subcommand_help(const Subcommand& command);

// Runs `command` on its words (without the program and subcommand names). --help prints
// subcommand_help and returns 0; a usage error prints "strand-studio NAME: MESSAGE (see --help)"
// and returns 2; any other error prints "strand-studio NAME: MESSAGE" and returns 1, or the
// exit code of a CommandFailure.
int run_subcommand(const Subcommand& command, const std::vector<std::string>& words);

}  // namespace ss::cli
