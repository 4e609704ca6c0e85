#pragma once
// A small command-line parser: `--name value` and `--flag` options, each declared up front, so an
// unknown option is an error naming it.
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ss::cli {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;   // without dashes
  std::string value;  // value placeholder for help ("FILE"), empty for a flag
  std::string help;
  std::string fallback = {};  // the value used when the option is absent, for help; may be empty
  bool repeatable = false;    // may be given more than once (get_all has every value)
};

class Args {
 public:
  // Parses argv-style words (without the program and subcommand). Throws UsageError.
  Args(const std::vector<std::string>& words, const std::vector<OptionSpec>& specs,
       std::size_t max_positional = 0);
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  // The value (the last one of a repeatable option).
  std::optional<std::string> get(const std::string& name) const;
  // Every value of the option, in the order given.
  std::vector<std::string> get_all(const std::string& name) const;
  const std::vector<std::string>& positional() const { return positional_; }

 private:
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
  std::vector<std::string> positional_;
};

// "1280x720" -> {1280, 720}; throws UsageError naming the option.
std::pair<int, int> parse_size(const std::string& text, const std::string& option);
// "30,10,1.2" -> three numbers; throws UsageError.
std::vector<float> parse_floats(const std::string& text, std::size_t count,
                                const std::string& option);
int parse_int(const std::string& text, const std::string& option);
// A finite number in [lo, hi]; throws UsageError naming the option otherwise.
double parse_real_in(const std::string& text, const std::string& option, double lo, double hi);
// A non-negative whole number in [lo, hi]; throws UsageError naming the option otherwise.
std::uint64_t parse_count_in(const std::string& text, const std::string& option, std::uint64_t lo,
                             std::uint64_t hi);
// A default value as help shows it: the shortest of %g.
std::string default_text(double value);
// Help text for the options of a subcommand: one line each, "(default FALLBACK)" after the help.
std::string options_help(const std::vector<OptionSpec>& specs);

}  // namespace ss::cli
