#include "app/cli/head_command.hpp"

#include "core/fit/fit_capture.hpp"
#include "core/io/mesh_file.hpp"
#include "core/metrics/head_metrics.hpp"

#include <cstdio>

#include <filesystem>
#include <iostream>

namespace ss::cli {

namespace {

namespace fs = std::filesystem;

struct HeadCommand {
  fs::path capture, mesh, out;
  fs::path truth;             // a labelled reference head to measure the result against
  bool use_template = false;  // ignore the folder's head.obj
};

HeadCommand parse_head(const Args& args) {
  HeadCommand c;
  const auto capture = args.get("capture"), out = args.get("out");
  if (!capture) throw UsageError("--capture DIR is required");
  if (!out) throw UsageError("--out FILE is required");
  c.capture = *capture;
  c.out = *out;
  if (!is_mesh_write_file(c.out)) throw UsageError("--out: expected a .ply or .obj file");
  if (auto m = args.get("mesh")) c.mesh = *m;
  c.use_template = args.has("template");
  if (auto t = args.get("truth")) c.truth = *t;
  if (c.use_template && !c.mesh.empty())
    throw UsageError("--mesh and --template exclude each other");
  return c;
}

int execute_head(const HeadCommand& c) {
  const fit::CaptureHead head =
      fit::find_capture_head(c.capture, {c.mesh, nullptr, c.use_template});
  std::cout << "head: " << head.method << "\n";
  for (const std::string& note : head.notes) std::cout << "note: " << note << "\n";
  write_mesh_file(c.out, *head.head);
  std::cout << "wrote " << c.out.string() << " (" << head.head->mesh.n_vertices() << " vertices, "
            << head.scalp_vertices << " scalp)\n";
  if (!c.truth.empty()) {
    const HeadAgreement a = compare_heads(read_mesh_file(c.truth), *head.head);
    char line[160];
    std::snprintf(line, sizeof line,
                  "mean distance %.2f mm, 95th percentile %.2f mm, scalp IoU %.3f",
                  1000 * a.mean_distance, 1000 * a.p95_distance, a.scalp_iou);
    std::cout << "against " << c.truth.string() << ": " << line << "\n";
  }
  return 0;
}

}  // namespace

const Subcommand& head_subcommand() {
  static const Subcommand command = make_subcommand<HeadCommand>(
      "head", kHeadSummary, kHeadUsage,
      {
          {"capture", "DIR", "capture folder (docs/capture-folder.md) with hair and body masks"},
          {"mesh", "M", "head mesh to align (.ply .obj, metres, y up, face towards +z)",
           "the folder's head.obj"},
          {"template", "", "fit the template bust even when the folder has a head.obj"},
          {"out", "FILE", "the labelled head (.ply keeps the labels; .obj drops them)"},
          {"truth", "M",
           "a labelled reference head (e.g. a synthetic capture's head_truth.ply) to measure "
           "the result against: mean distance and scalp IoU"},
      },
      0, parse_head, execute_head);
  return command;
}

}  // namespace ss::cli
