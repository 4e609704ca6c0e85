#include "app/cli/convert_command.hpp"

#include "core/io/file_formats.hpp"
#include "core/io/scene_export.hpp"
#include "core/io/strand_file.hpp"

#include <charconv>
#include <cmath>
#include <iostream>

namespace ss::cli {

namespace {

struct ConvertCommand {
  std::string in, out;
  StrandImportOptions options;
  ExportPreset preset = export_presets().front();
};

bool writes_strands_or_scene(const FileFormat& f) {
  return f.writes_strands || f.writes_scene;
}

ConvertCommand parse_convert(const Args& args) {
  ConvertCommand c;
  if (args.positional().size() != 2) throw UsageError("expected IN and OUT file names");
  c.in = args.positional()[0];
  c.out = args.positional()[1];
  if (!is_strand_file(c.in))
    throw UsageError(c.in + ": unknown strand file extension (" +
                     extension_list([](const FileFormat& f) { return f.reads_strands; }) + ")");
  if (!is_strand_write_file(c.out) && !is_scene_export_file(c.out))
    throw UsageError(c.out + ": cannot write strands as this extension (" +
                     extension_list(writes_strands_or_scene) + ")");
  if (auto s = args.get("scale")) {
    float v = 0;
    const auto r = std::from_chars(s->data(), s->data() + s->size(), v);
    if (r.ec != std::errc() || r.ptr != s->data() + s->size() || !std::isfinite(v) || v <= 0)
      throw UsageError("--scale: '" + *s + "' is not a positive number");
    c.options.scale = v;
  }
  if (auto u = args.get("up")) {
    if (*u != "y" && *u != "z") throw UsageError("--up: expected y or z, got '" + *u + "'");
    c.options.up = (*u)[0];
  }
  if (auto p = args.get("preset")) {
    const ExportPreset* preset = find_export_preset(*p);
    if (!preset)
      throw UsageError("--preset: unknown preset '" + *p + "' (" + export_preset_names() + ")");
    c.preset = *preset;
  }
  return c;
}

int convert(const ConvertCommand& c) {
  std::string note;
  const StrandSetData strands = read_strands(c.in, c.options, &note);
  if (!note.empty()) std::cout << c.in << ": " << note << "\n";
  const ExportSummary s =
      export_strands(c.out, strands, std::filesystem::path(c.in).stem().string(), c.preset);
  for (const std::string& n : s.notes) std::cout << "note: " << n << "\n";
  std::cout << "wrote " << c.out << " (" << strands.strand_count() << " strands, "
            << strands.point_count() << " points; " << c.preset.description << ")\n";
  return 0;
}

}  // namespace

const Subcommand& convert_subcommand() {
  static const Subcommand command = make_subcommand<ConvertCommand>(
      "convert", kConvertSummary, kConvertUsage,
      {{"scale", "S", "multiply the input by S to get metres (default: guessed from its size)"},
       {"up", "y|z", "the input's up axis (default: z for .hair, else guessed from the strands)"},
       {"preset", "NAME",
        "units and up axis to write: " + export_preset_names() +
            " (glTF stays metres, y up by definition and records the preset)",
        "studio"}},
      2, parse_convert, convert);
  return command;
}

const std::vector<OptionSpec>& convert_options() {
  return convert_subcommand().options;
}

int run_convert(const std::vector<std::string>& words) {
  return run_subcommand(convert_subcommand(), words);
}

}  // namespace ss::cli
