#include "app/cli/groom_command.hpp"

#include "core/geom/hair_volume.hpp"
#include "core/geom/surface_query.hpp"
#include "core/groom/groom.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/project_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/synthetic/demo_scene.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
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

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// Everything a groom needs, whichever source it came from.
struct Source {
  std::string name;  // for messages
  std::shared_ptr<const MeshData> mesh;
  std::shared_ptr<const GuideSetData> guides;
  std::shared_ptr<const StrandSetData> volume_strands;  // null: the fibres themselves
  std::string volume_from;
};

Source demo_source(const std::string& style) {
  synthetic::HairPreset preset;
  if (!synthetic::parse_hair_preset(style, &preset))
    throw UsageError("--demo: unknown style '" + style + "' (straight, wavy, curly)");
  Scene scene;
  const synthetic::DemoNodes nodes = synthetic::build_demo_scene(scene, preset);
  Source s;
  s.name = "demo " + style;
  s.mesh = scene.find(nodes.head)->as<MeshData>();
  s.guides = scene.find(nodes.guides)->as<GuideSetData>();
  s.volume_strands = scene.find(nodes.hair)->as<StrandSetData>();
  s.volume_from = "the demo's hairstyle";
  return s;
}

Source project_source(const std::string& path) {
  Scene scene;
  load_project(path, scene);
  Source s;
  s.name = path;
  NodeId mesh_id = 0;
  for (NodeId id : scene.nodes_of_kind(NodeKind::Mesh)) {
    auto mesh = scene.find(id)->as<MeshData>();
    if (mesh && groom::labelled_area(*mesh, RegionLabel::Scalp) > 0) {
      s.mesh = mesh;
      mesh_id = id;
      break;
    }
  }
  if (!s.mesh) throw std::runtime_error(path + ": no mesh with a scalp-labelled region");
  std::shared_ptr<const GuideSetData> any;
  for (NodeId id : scene.nodes_of_kind(NodeKind::GuideSet)) {
    auto g = scene.find(id)->as<GuideSetData>();
    if (!g || g->curves.strand_count() == 0) continue;
    if (!any) any = g;
    if (g->mesh == mesh_id) {
      s.guides = g;
      break;
    }
  }
  if (!s.guides) s.guides = any;
  if (!s.guides) throw std::runtime_error(path + ": no guide set with guides");
  if (const Node* hair = scene.first_of_kind(NodeKind::StrandSet)) {
    s.volume_strands = hair->as<StrandSetData>();
    if (s.volume_strands) s.volume_from = "strand set '" + hair->name + "'";
  }
  return s;
}

Source mesh_source(const std::string& mesh_path, const std::string& label_text,
                   const std::string& guides_path, RegionLabel* label) {
  *label = parse_label(label_text);
  Source s;
  s.name = mesh_path;
  auto mesh = std::make_shared<MeshData>(read_mesh_file(mesh_path));
  if (!mesh->has_labels())
    throw std::runtime_error(mesh_path +
                             ": the mesh has no per-vertex labels (a PLY 'label' property)");
  if (groom::labelled_area(*mesh, *label) <= 0)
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

}  // namespace

const std::vector<OptionSpec>& groom_options() {
  static const std::vector<OptionSpec> options = {
      {"project", "P", "grow on the first scalp mesh of this project (.ssproj) from its guides"},
      {"demo", "STYLE", "grow on the demo head from its guides: straight, wavy or curly"},
      {"mesh", "M", "grow on this mesh (.ply with a per-vertex 'label' property, or .obj)"},
      {"scalp-label", "L", "with --mesh: the label of the scalp (a name such as scalp, or 0-255)"},
      {"guides", "G", "with --mesh: guide curves (.hair .data .bin .ply .obj), root first"},
      {"count", "K", "number of fibres (default 10000)"},
      {"out", "FILE", "output strands (.hair .data .bin .ply .obj)"},
      {"points", "N", "points per fibre (default 100)"},
      {"seed", "S", "seed of roots, frizz and length variation (default 1)"},
      {"weights", "W", "inverse-distance (default), inverse-squared or barycentric"},
      {"clump", "C", "pull towards the nearest guide at the tip, 0-1 (default 0)"},
      {"frizz", "A", "noise amplitude at the tip in metres (default 0)"},
      {"length-variation", "V", "fibre length varies by +-V, 0-0.99 (default 0)"},
      {"no-contain", "", "do not keep fibres inside the hair volume"},
      {"help", "", "show this help"}};
  return options;
}

int run_groom(const std::vector<std::string>& words) {
  groom::GroomDescription description;
  std::string out;
  std::optional<std::string> project, demo, mesh, label, guides;
  bool contain = true;
  try {
    const Args args(words, groom_options(), 0);
    if (args.has("help")) {
      std::cout << "usage: " << kGroomUsage << "\n\n"
                << kGroomSummary << "\n\noptions:\n"
                << options_help(groom_options());
      return 0;
    }
    project = args.get("project");
    demo = args.get("demo");
    mesh = args.get("mesh");
    label = args.get("scalp-label");
    guides = args.get("guides");
    const int sources = (project ? 1 : 0) + (demo ? 1 : 0) + (mesh ? 1 : 0);
    if (sources != 1) throw UsageError("give exactly one of --project P, --demo STYLE or --mesh M");
    if (mesh && (!label || !guides))
      throw UsageError("--mesh needs --scalp-label L and --guides G");
    if (!mesh && (label || guides)) throw UsageError("--scalp-label and --guides go with --mesh");
    if (label) parse_label(*label);
    const auto o = args.get("out");
    if (!o) throw UsageError("--out FILE is required");
    out = *o;
    if (!is_strand_file(out))
      throw UsageError(out + ": unknown strand file extension (.hair, .data, .bin, .ply, .obj)");
    if (auto c = args.get("count")) {
      const std::uint64_t k = parse_count_in(*c, "count", 0, UINT64_MAX);
      if (k < 1 || k > 4'000'000) throw UsageError("--count: " + *c + " outside [1, 4000000]");
      description.fibre_count = static_cast<std::size_t>(k);
    }
    if (auto p = args.get("points")) {
      const std::uint64_t n = parse_count_in(*p, "points", 0, UINT64_MAX);
      if (n < 2 || n > 65535) throw UsageError("--points: " + *p + " outside [2, 65535]");
      description.fibres.points = static_cast<std::uint32_t>(n);
    }
    if (description.fibre_count * description.fibres.points > 400'000'000ull)
      throw UsageError("--count x --points: more than 400 million points");
    if (auto s = args.get("seed")) {
      description.root_seed = parse_count_in(*s, "seed", 0, UINT64_MAX);
      description.fibres.seed = description.root_seed;
    }
    if (auto w = args.get("weights");
        w && !groom::parse_fibre_weighting(*w, &description.binding.weighting))
      throw UsageError("--weights: unknown scheme '" + *w +
                       "' (inverse-distance, inverse-squared, barycentric)");
    if (auto c = args.get("clump")) description.fibres.clump = parse_real_in(*c, "clump", 0, 1);
    if (auto f = args.get("frizz")) description.fibres.frizz = parse_real_in(*f, "frizz", 0, 0.5f);
    if (auto v = args.get("length-variation"))
      description.fibres.length_variation = parse_real_in(*v, "length-variation", 0, 0.99f);
    contain = !args.has("no-contain");
  } catch (const UsageError& e) {
    std::cerr << "strand-studio groom: " << e.what() << " (see --help)\n";
    return 2;
  }

  try {
    const auto t0 = std::chrono::steady_clock::now();
    Source src;
    if (demo) {
      src = demo_source(*demo);
    } else if (project) {
      src = project_source(*project);
    } else {
      src = mesh_source(*mesh, *label, *guides, &description.scalp_label);
    }
    std::cout << src.name << ": " << src.mesh->mesh.n_vertices() << "-vertex mesh, "
              << src.guides->curves.strand_count() << " guides\n";

    groom::FibreGenerator generator;
    description.fibres.contain = false;
    StrandSetData fibres = generator.generate(src.mesh, *src.guides, description);
    char line[256];
    std::snprintf(line, sizeof(line), "roots: %zu on %.1f cm^2 of %s (%.0f ms)\n",
                  generator.roots().size(),
                  1e4 * groom::labelled_area(*src.mesh, description.scalp_label),
                  region_label_name(description.scalp_label), ms_since(t0));
    std::cout << line;

    if (contain) {
      const geom::SurfaceQuery query(
          {geom::SurfaceMesh{std::shared_ptr<const MeshData>(src.mesh)}});
      if (!query.is_closed(0)) {
        std::cout << "note: " << src.name
                  << " is not a closed mesh, so fibres are not kept inside a hair volume\n";
      } else {
        const auto t1 = std::chrono::steady_clock::now();
        const StrandSetData& around = src.volume_strands ? *src.volume_strands : fibres;
        const std::string from = src.volume_strands ? src.volume_from : "the fibres themselves";
        const geom::HairVolume volume = geom::build_hair_volume(*src.mesh, around);
        const double before = geom::hair_volume_inside_fraction(volume, fibres);
        description.fibres.contain = true;
        fibres = generator.generate(src.mesh, *src.guides, description, &volume);
        std::snprintf(line, sizeof(line),
                      "hair volume from %s: %zu-vertex outer surface (%.0f ms); fibre points "
                      "inside %.2f%% (%.2f%% before containment)\n",
                      from.c_str(), volume.surface->mesh.n_vertices(), ms_since(t1),
                      100.0 * geom::hair_volume_inside_fraction(volume, fibres), 100.0 * before);
        std::cout << line;
      }
    }
    write_strands(out, fibres);
    std::cout << "wrote " << out << " (" << fibres.strand_count() << " fibres, "
              << fibres.point_count() << " points)\n";
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "strand-studio groom: " << e.what() << " (see --help)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio groom: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss::cli
