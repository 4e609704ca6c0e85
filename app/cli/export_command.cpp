#include "app/cli/export_command.hpp"

#include "app/cli/simulate_command.hpp"

#include "core/capture/capture_scene.hpp"
#include "core/io/file_formats.hpp"
#include "core/io/project_file.hpp"
#include "core/io/scene_export.hpp"
#include "core/synthetic/demo_scene.hpp"

#include <filesystem>
#include <iostream>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

struct ExportCommand {
  std::optional<fs::path> project, capture;
  std::optional<std::string> demo;
  fs::path out;
  SceneExportOptions options;
  // With a track: the hair baked under it and written animated, as `simulate --out FILE` does.
  std::optional<std::string> track, frames;
};

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> names;
  std::size_t from = 0;
  while (from <= list.size()) {
    const std::size_t comma = std::min(list.find(',', from), list.size());
    if (comma > from) names.push_back(list.substr(from, comma - from));
    from = comma + 1;
  }
  if (names.empty()) throw UsageError("--nodes: give one or more node names, comma separated");
  return names;
}

ExportCommand parse_export(const Args& args) {
  ExportCommand c;
  if (args.has("project") + args.has("demo") + args.has("capture") != 1)
    throw UsageError("give exactly one of --project P, --demo STYLE or --capture DIR");
  if (auto p = args.get("project")) c.project = *p;
  if (auto d = args.get("demo")) {
    synthetic::HairPreset preset;
    if (!synthetic::parse_hair_preset(*d, &preset))
      throw UsageError("--demo: unknown style '" + *d + "' (straight, wavy, curly)");
    c.demo = *d;
  }
  if (auto d = args.get("capture")) c.capture = *d;
  const auto out = args.get("out");
  if (!out) throw UsageError("--out FILE is required");
  c.out = *out;
  if (!is_scene_export_file(c.out))
    throw UsageError(c.out.string() + ": cannot write a scene as this extension (" +
                     extension_list([](const FileFormat& f) { return f.writes_scene; }) + ")");
  if (auto n = args.get("nodes")) c.options.nodes = split_names(*n);
  if (auto p = args.get("preset")) {
    const ExportPreset* preset = find_export_preset(*p);
    if (!preset)
      throw UsageError("--preset: unknown preset '" + *p + "' (" + export_preset_names() + ")");
    c.options.preset = *preset;
  }
  c.options.only_visible = !args.has("hidden");
  c.track = args.get("track");
  c.frames = args.get("frames");
  if (c.track.has_value() != c.frames.has_value())
    throw UsageError("--track and --frames go together");
  if (c.track && c.capture) throw UsageError("--track needs --demo or --project");
  if (c.track && (args.has("nodes") || args.has("hidden")))
    throw UsageError(
        "--track writes the animated hair and the head; --nodes and --hidden do not "
        "apply");
  return c;
}

Scene export_source(const ExportCommand& c) {
  Scene scene;
  if (c.project) {
    load_project(*c.project, scene);
  } else if (c.demo) {
    synthetic::HairPreset preset;
    synthetic::parse_hair_preset(*c.demo, &preset);
    synthetic::build_demo_scene(scene, preset);
  } else {
    std::vector<std::string> problems;
    scene = read_capture_scene(*c.capture, problems);
    for (const std::string& p : problems) std::cout << "note: " << p << "\n";
  }
  return scene;
}

// The baked animation goes through simulate's own pipeline (one code path for the bake and its
// file); the preset and output are passed on.
int export_animated(const ExportCommand& c) {
  std::vector<std::string> words = {"--track", *c.track,       "--frames", *c.frames,
                                    "--out",   c.out.string(), "--preset", c.options.preset.name};
  if (c.demo) words.insert(words.begin(), {"--demo", *c.demo});
  if (c.project) words.insert(words.begin(), {"--project", c.project->string()});
  return run_subcommand(simulate_subcommand(), words);
}

int execute_export(const ExportCommand& c) {
  if (c.track) return export_animated(c);
  const Scene scene = export_source(c);
  const ExportSummary s = export_scene(c.out, scene, c.options);
  for (const std::string& note : s.notes) std::cout << "note: " << note << "\n";
  std::cout << "wrote " << c.out.string() << " for " << c.options.preset.description << " ("
            << s.meshes << " meshes, " << s.triangles << " triangles, " << s.strand_sets
            << " strand sets, " << s.segments << " segments, " << s.cameras << " cameras)\n";
  return 0;
}

std::string preset_help() {
  std::string text = "units and up axis of the destination:";
  for (const ExportPreset& p : export_presets()) text += " " + p.name + " (" + p.description + ")";
  return text;
}

}  // namespace

const Subcommand& export_subcommand() {
  static const Subcommand command = make_subcommand<ExportCommand>(
      "export", kExportSummary, kExportUsage,
      {
          {"project", "P", "export this project (.ssproj)"},
          {"demo", "STYLE", "export the demo scene: straight, wavy or curly"},
          {"capture", "DIR", "export a capture folder's cameras, ground truth and head"},
          {"out", "FILE", "the file: .glb, .gltf (glTF 2.0) or .usda (USD text)"},
          {"nodes", "NAME,...", "only these nodes (and what is under them)", "every node"},
          {"preset", "NAME", preset_help(), "studio"},
          {"hidden", "", "also write hidden nodes"},
          {"track", "T",
           "bake the hair under this head motion (nod, shake, turn, walk or a track file) and "
           "write it animated with the head (.glb or .usda), as simulate --out FILE does"},
          {"frames", "N", "with --track: frames to bake"},
      },
      0, parse_export, execute_export);
  return command;
}

}  // namespace ss::cli
