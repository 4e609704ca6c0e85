#include "app/cli/subcommand.hpp"

#include <iostream>

namespace ss::cli {

std::string subcommand_help(const Subcommand& command) {
  return "usage: " + command.usage + "\n\n" + command.summary + "\n\noptions:\n" +
         options_help(command.options);
}

int run_subcommand(const Subcommand& command, const std::vector<std::string>& words) {
  try {
    const Args args(words, command.options, command.max_positional);
    if (args.has("help")) {
      std::cout << subcommand_help(command);
      return 0;
    }
    return command.run(args);
  } catch (const UsageError& e) {
    std::cerr << "strand-studio " << command.name << ": " << e.what() << " (see --help)\n";
    return 2;
  } catch (const CommandFailure& e) {
    std::cerr << "strand-studio " << command.name << ": " << e.what() << "\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "strand-studio " << command.name << ": " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
