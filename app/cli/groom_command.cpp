#include "app/cli/groom_command.hpp"

#include "core/io/file_formats.hpp"
#include "core/io/scene_export.hpp"

#include "core/groom/fibre_job.hpp"
#include "core/groom/scalp_sampling.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

namespace ss::cli {

namespace {

// A label by name (scalp, hair, body, face, unlabelled) or number 0-255.
RegionLabel parse_label(const std::string& text) {
  for (int l = 0; l <= 4; ++l)
    if (text == region_label_name(static_cast<RegionLabel>(l))) return static_cast<RegionLabel>(l);
  const std::uint64_t v = parse_count_in(text, "scalp-label", 0, UINT64_MAX);
  if (v > 255) throw UsageError("--scalp-label: " + text + " outside [0, 255]");
  return static_cast<RegionLabel>(v);
}

groom::FibreSource mesh_source(const std::string& mesh_path, const std::string& label_text,
                               const std::string& guides_path, RegionLabel label) {
  groom::FibreSource s;
  s.name = mesh_path;
  auto mesh = std::make_shared<MeshData>(read_mesh_file(mesh_path));
  if (!mesh->has_labels())
    throw std::runtime_error(mesh_path +
                             ": the mesh has no per-vertex labels (a PLY 'label' property)");
  if (groom::labelled_area(*mesh, label) <= 0)
    throw std::runtime_error(mesh_path + ": no face has all three corners labelled " + label_text);
  s.mesh = mesh;
  std::string note;
  auto guides = std::make_shared<GuideSetData>();
  guides->curves = read_strands(guides_path, StrandImportOptions{}, &note);
  if (!note.empty()) std::cout << guides_path << ": " << note << "\n";
  if (guides->curves.strand_count() == 0) throw std::runtime_error(guides_path + ": no guides");
  guides->root_faces.assign(guides->curves.strand_count(), -1);
  guides->curves.root_normals.resize(0, 3);
  s.guides = guides;
  return s;
}

struct GroomCommand {
  groom::FibreJobOptions job;
  std::optional<std::string> project, demo, mesh, label, guides;
  std::string out;
  ExportPreset preset = export_presets().front();
};

void parse_groom_source(const Args& args, GroomCommand& c) {
  c.project = args.get("project");
  c.demo = args.get("demo");
  c.mesh = args.get("mesh");
  c.label = args.get("scalp-label");
  c.guides = args.get("guides");
  const int sources = (c.project ? 1 : 0) + (c.demo ? 1 : 0) + (c.mesh ? 1 : 0);
  if (sources != 1) throw UsageError("give exactly one of --project P, --demo STYLE or --mesh M");
  if (c.mesh && (!c.label || !c.guides))
    throw UsageError("--mesh needs --scalp-label L and --guides G");
  if (!c.mesh && (c.label || c.guides))
    throw UsageError("--scalp-label and --guides go with --mesh");
  if (c.label) c.job.description.scalp_label = parse_label(*c.label);
  synthetic::HairPreset preset;
  if (c.demo && !synthetic::parse_hair_preset(*c.demo, &preset))
    throw UsageError("--demo: unknown style '" + *c.demo + "' (straight, wavy, curly)");
}

void parse_fibre_shape(const Args& args, groom::GroomDescription& d) {
  if (auto c = args.get("count")) {
    const std::uint64_t k = parse_count_in(*c, "count", 0, UINT64_MAX);
    if (k < 1 || k > 4'000'000) throw UsageError("--count: " + *c + " outside [1, 4000000]");
    d.fibre_count = static_cast<std::size_t>(k);
  }
  if (auto p = args.get("points")) {
    const std::uint64_t n = parse_count_in(*p, "points", 0, UINT64_MAX);
    if (n < 2 || n > 65535) throw UsageError("--points: " + *p + " outside [2, 65535]");
    d.fibres.points = static_cast<std::uint32_t>(n);
  }
  if (d.fibre_count * d.fibres.points > 400'000'000ull)
    throw UsageError("--count x --points: more than 400 million points");
  if (auto s = args.get("seed")) {
    d.root_seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
    d.fibres.seed = d.root_seed;
  }
  if (auto w = args.get("weights"); w && !groom::parse_fibre_weighting(*w, &d.binding.weighting))
    throw UsageError("--weights: unknown scheme '" + *w +
                     "' (inverse-distance, inverse-squared, barycentric)");
  if (auto c = args.get("clump")) d.fibres.clump = parse_real_in(*c, "clump", 0, 1);
  if (auto f = args.get("frizz")) d.fibres.frizz = parse_real_in(*f, "frizz", 0, 0.5f);
  if (auto v = args.get("length-variation"))
    d.fibres.length_variation = parse_real_in(*v, "length-variation", 0, 0.99f);
}

GroomCommand parse_groom(const Args& args) {
  GroomCommand c;
  parse_groom_source(args, c);
  const auto o = args.get("out");
  if (!o) throw UsageError("--out FILE is required");
  c.out = *o;
  if (!is_strand_write_file(c.out) && !is_scene_export_file(c.out))
    throw UsageError(
        c.out + ": cannot write fibres as this extension (" +
        extension_list([](const FileFormat& f) { return f.writes_strands || f.writes_scene; }) +
        ")");
  if (auto p = args.get("preset")) {
    const ExportPreset* preset = find_export_preset(*p);
    if (!preset)
      throw UsageError("--preset: unknown preset '" + *p + "' (" + export_preset_names() + ")");
    c.preset = *preset;
  }
  parse_fibre_shape(args, c.job.description);
  c.job.contain = !args.has("no-contain");
  return c;
}

groom::FibreSource groom_source(const GroomCommand& c) {
  if (c.demo) {
    synthetic::HairPreset preset;
    synthetic::parse_hair_preset(*c.demo, &preset);
    return groom::demo_fibre_source(preset);
  }
  if (c.project) {
    Scene scene;
    load_project(*c.project, scene);
    return groom::scene_fibre_source(scene, *c.project);
  }
  return mesh_source(*c.mesh, *c.label, *c.guides, c.job.description.scalp_label);
}

void print_growth(const groom::FibreJobResult& r, RegionLabel scalp_label) {
  char line[256];
  std::snprintf(line, sizeof(line), "roots: %zu on %.1f cm^2 of %s (%.0f ms)\n", r.roots,
                1e4 * r.scalp_area_m2, region_label_name(scalp_label), r.roots_ms);
  std::cout << line;
  if (!r.note.empty()) std::cout << "note: " << r.note << "\n";
  if (!r.volume) return;
  std::snprintf(line, sizeof(line),
                "hair volume from %s: %zu-vertex outer surface (%.0f ms); fibre points "
                "inside %.2f%% (%.2f%% before containment)\n",
                r.volume_from.c_str(), r.volume->surface->mesh.n_vertices(), r.volume_ms,
                100.0 * r.inside_after, 100.0 * r.inside_before);
  std::cout << line;
}

// Strand formats get the fibres; scene formats the whole groom: head, guides and fibres.
void write_groom(const GroomCommand& c, const groom::FibreSource& src,
                 const StrandSetData& fibres) {
  if (!is_scene_export_file(c.out)) {
    export_strands(c.out, fibres, "Hair", c.preset);
    return;
  }
  Scene scene;
  const NodeId head = scene.add("Head", src.mesh);
  auto guides = std::make_shared<GuideSetData>(*src.guides);
  guides->mesh = head;
  scene.add("Guides", std::shared_ptr<const GuideSetData>(std::move(guides)));
  scene.add("Hair", std::make_shared<const StrandSetData>(fibres));
  SceneExportOptions options;
  options.preset = c.preset;
  const ExportSummary s = export_scene(c.out, scene, options);
  for (const std::string& note : s.notes) std::cout << "note: " << note << "\n";
}

int groom_fibres(const GroomCommand& c) {
  const groom::FibreSource src = groom_source(c);
  std::cout << src.name << ": " << src.mesh->mesh.n_vertices() << "-vertex mesh, "
            << src.guides->curves.strand_count() << " guides\n";
  const groom::FibreJobResult r = groom::run_fibre_job(src, c.job);
  print_growth(r, c.job.description.scalp_label);
  write_groom(c, src, r.fibres);
  std::cout << "wrote " << c.out << " (" << r.fibres.strand_count() << " fibres, "
            << r.fibres.point_count() << " points)\n";
  return 0;
}

}  // namespace

const Subcommand& groom_subcommand() {
  static const groom::GroomDescription kDefaults;
  static const Subcommand command = make_subcommand<GroomCommand>(
      "groom", kGroomSummary, kGroomUsage,
      {
          {"project", "P",
           "grow on the first scalp mesh of this project (.ssproj) from its guides"},
          {"demo", "STYLE", "grow on the demo head from its guides: straight, wavy or curly"},
          {"mesh", "M", "grow on this mesh (.ply with a per-vertex 'label' property, or .obj)"},
          {"scalp-label", "L",
           "with --mesh: the label of the scalp (a name such as scalp, or 0-255)"},
          {"guides", "G", "with --mesh: guide curves (.hair .data .bin .ply .obj), root first"},
          {"count", "K", "number of fibres", default_text(kDefaults.fibre_count)},
          {"out", "FILE",
           "output fibres (.hair .data .bin .ply .obj), or the groom with its head and guides "
           "(.glb .gltf .usda)"},
          {"preset", "NAME", "units and up axis to write: " + export_preset_names(), "studio"},
          {"points", "N", "points per fibre", default_text(kDefaults.fibres.points)},
          {"seed", "S", "seed of roots, frizz and length variation",
           default_text(static_cast<double>(kDefaults.root_seed))},
          {"weights", "W", "inverse-distance (default), inverse-squared or barycentric"},
          {"clump", "C", "pull towards the nearest guide at the tip, 0-1",
           default_text(kDefaults.fibres.clump)},
          {"frizz", "A", "noise amplitude at the tip in metres",
           default_text(kDefaults.fibres.frizz)},
          {"length-variation", "V", "fibre length varies by +-V, 0-0.99",
           default_text(kDefaults.fibres.length_variation)},
          {"no-contain", "", "do not keep fibres inside the hair volume"},
      },
      0, parse_groom, groom_fibres);
  return command;
}

const std::vector<OptionSpec>& groom_options() {
  return groom_subcommand().options;
}

int run_groom(const std::vector<std::string>& words) {
  return run_subcommand(groom_subcommand(), words);
}

}  // namespace ss::cli
