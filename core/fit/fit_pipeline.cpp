#include "core/fit/fit_pipeline.hpp"

#include "core/io/file_error.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"

#include <stdexcept>
#include <system_error>

namespace ss::fit {

namespace fs = std::filesystem;

const char* init_method_name(InitMethod method) {
  return method == InitMethod::Grow ? "grow" : "groom";
}

bool parse_init_method(const std::string& name, InitMethod* method) {
  if (name == "groom")
    *method = InitMethod::Groom;
  else if (name == "grow")
    *method = InitMethod::Grow;
  else
    return false;
  return true;
}

FitOptions default_capture_fit_options() {
  FitOptions o;
  o.iterations = 400;
  o.views_per_iteration = 0;
  o.snapshot_every = 10;
  return o;
}

namespace {

// Shares of the preparation, for the progress fraction.
constexpr double kReadShare = 0.8, kProblemShare = 0.15;

void report(const std::function<bool(double)>& progress, double fraction) {
  if (progress && !progress(fraction)) throw std::runtime_error("cancelled");
}

// The ground truth in the fit's frame (metres, y up), or none. The capture's own strands.hair is
// in the capture's units and axes (capture.json); another file is read as read_strands guesses.
std::optional<StrandSetData> read_ground_truth(const FitJobOptions& options,
                                               const FitCapture& capture, fs::path* path,
                                               std::vector<std::string>& notes) {
  if (!options.score) return std::nullopt;
  *path = options.ground_truth.empty() ? capture.ground_truth : options.ground_truth;
  if (path->empty()) return std::nullopt;
  StrandImportOptions import;
  std::error_code ec;
  if (!capture.ground_truth.empty() && fs::equivalent(*path, capture.ground_truth, ec)) {
    import.scale = static_cast<float>(capture.scale);
    import.up = capture.up;
  }
  std::string note;
  StrandSetData truth = read_strands(*path, import, &note);
  if (!note.empty()) notes.push_back(path->string() + ": " + note);
  if (truth.strand_count() == 0) throw FileError(*path, "no strands");
  return truth;
}

std::shared_ptr<const MeshData> hair_surface(const FitJobOptions& options, std::string* name) {
  if (options.hair_mesh_data) {
    *name = options.hair_mesh_data->source_path.empty() ? "the given hair mesh"
                                                        : options.hair_mesh_data->source_path;
    return options.hair_mesh_data;
  }
  if (options.hair_mesh.empty()) {
    *name = "visual hull";
    return nullptr;
  }
  *name = options.hair_mesh.string();
  auto mesh = std::make_shared<MeshData>(read_mesh_file(options.hair_mesh));
  mesh->source_path = options.hair_mesh.string();
  return mesh;
}

}  // namespace

FitSetup prepare_fit(const FitJobOptions& options, const std::function<bool(double)>& progress) {
  FitCaptureOptions capture_options;
  capture_options.head_mesh = options.head_mesh;
  capture_options.head_data = options.head_mesh_data;
  capture_options.threads = options.threads;
  FitCapture capture = load_fit_capture(options.capture, capture_options, [&](double f) {
    return !progress || progress(kReadShare * f);
  });
  FitSetup setup;
  setup.head = capture.head;
  setup.notes = capture.notes;
  // Read before the problem is built, so a bad file fails early.
  setup.truth = read_ground_truth(options, capture, &setup.truth_path, setup.notes);
  const std::shared_ptr<const MeshData> hair = hair_surface(options, &setup.surface);
  report(progress, kReadShare);
  setup.problem = build_fit_problem(capture.views, *capture.head, hair.get());
  capture.views.clear();  // the problem holds its own copy of every plane
  capture.views.shrink_to_fit();
  report(progress, kReadShare + kProblemShare);
  setup.initial = options.init == InitMethod::Grow
                      ? init_grow(setup.problem, *setup.head, options.init_options)
                      : init_groom(*setup.head, options.init_options);
  report(progress, 1.0);
  return setup;
}

}  // namespace ss::fit
