#include "app/cli/convert_command.hpp"

#include "core/io/strand_file.hpp"

#include <charconv>
#include <cmath>
#include <iostream>

namespace ss::cli {

const std::vector<OptionSpec>& convert_options() {
  static const std::vector<OptionSpec> options = {
      {"scale", "S", "multiply the input by S to get metres (default: guessed from its size)"},
      {"up", "y|z", "the input's up axis (default: z for .hair, else guessed from the strands)"},
      {"help", "", "show this help"}};
  return options;
}

int run_convert(const std::vector<std::string>& words) {
  StrandImportOptions options;
  std::string in, out;
  try {
    const Args args(words, convert_options(), 2);
    if (args.has("help")) {
      std::cout << "usage: " << kConvertUsage << "\n\n"
                << kConvertSummary << "\n\noptions:\n"
                << options_help(convert_options());
      return 0;
    }
    if (args.positional().size() != 2) throw UsageError("expected IN and OUT file names");
    in = args.positional()[0];
    out = args.positional()[1];
    for (const std::string* f : {&in, &out})
      if (!is_strand_file(*f))
        throw UsageError(*f + ": unknown strand file extension (.hair, .data, .bin, .ply, .obj)");
    if (auto s = args.get("scale")) {
      float v = 0;
      const auto r = std::from_chars(s->data(), s->data() + s->size(), v);
      if (r.ec != std::errc() || r.ptr != s->data() + s->size() || !std::isfinite(v) || v <= 0)
        throw UsageError("--scale: '" + *s + "' is not a positive number");
      options.scale = v;
    }
    if (auto u = args.get("up")) {
      if (*u != "y" && *u != "z") throw UsageError("--up: expected y or z, got '" + *u + "'");
      options.up = (*u)[0];
    }
  } catch (const UsageError& e) {
    std::cerr << "strand-studio convert: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    std::string note;
    const StrandSetData strands = read_strands(in, options, &note);
    if (!note.empty()) std::cout << in << ": " << note << "\n";
    write_strands(out, strands);
    std::cout << "wrote " << out << " (" << strands.strand_count() << " strands, "
              << strands.point_count() << " points)\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio convert: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
