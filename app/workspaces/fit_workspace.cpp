#include "app/workspaces/fit_workspace.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "app/workspaces/capture_workspace.hpp"
#include "core/capture/capture_composite.hpp"
#include "core/orientation/orientation_error.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

using Clock = std::chrono::steady_clock;

// Heat map of the π-periodic angle between the strands' projected direction and the map, inside
// the weighted hair pixels (0 blue .. 90° red); other hair pixels grey, the rest dark.
Image8 error_heat_image(const fit::FitView& view, const StrandSetData& strands,
                        const MeshData* head, double* mean_degrees) {
  const std::vector<float> direction = strand_direction_image(view.camera, strands, head, 1.4f, 1);
  Image8 out{view.width, view.height, 3,
             std::vector<std::uint8_t>(static_cast<std::size_t>(view.width) * view.height * 3)};
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < direction.size(); ++i) {
    std::uint8_t* px = &out.pixels[i * 3];
    const bool hair = view.weight[i] > 0.f && std::isfinite(view.angle[i]);
    if (hair && std::isfinite(direction[i])) {
      const double e = orientation_distance(direction[i], view.angle[i]);
      sum += e;
      ++count;
      const Eigen::Vector3f c = heat_color(static_cast<float>(e / (0.5 * M_PI)));
      for (int k = 0; k < 3; ++k)
        px[k] = static_cast<std::uint8_t>(std::clamp(c[k], 0.f, 1.f) * 255.f + 0.5f);
    } else {
      const std::uint8_t v = hair ? 70 : 24;
      px[0] = px[1] = px[2] = v;
    }
  }
  *mean_degrees = count ? sum / static_cast<double>(count) * 180.0 / M_PI : 0.0;
  return out;
}

// Publishes a snapshot of the run's strands (with P/R/F, and the error image when asked) to the
// UI under the run's mutex.
class FitSnapshots {
 public:
  FitSnapshots(FitRun& run, const fit::FitSetup& setup) : run_(run), setup_(setup) {}

  void publish(const StrandSetData& strands, int iteration, bool with_image) {
    auto copy = std::make_shared<const StrandSetData>(strands);
    std::vector<PrfScore> scores;
    if (setup_.truth) scores = strand_prf(*copy, *setup_.truth);
    Image8 image;
    double mean = 0;
    const int view = std::clamp(run_.error_view_request.load(), 0,
                                static_cast<int>(setup_.problem.views.size()) - 1);
    if (with_image)
      image = error_heat_image(setup_.problem.views[static_cast<std::size_t>(view)], *copy,
                               setup_.head.get(), &mean);
    std::lock_guard<std::mutex> lock(run_.mutex);
    run_.latest = copy;
    if (iteration == 0) run_.initial = copy;
    run_.latest_iteration = iteration;
    ++run_.latest_version;
    if (setup_.truth) run_.prf.emplace_back(iteration, std::move(scores));
    if (with_image) {
      run_.error_image = std::move(image);
      run_.error_view = view;
      run_.error_mean_degrees = mean;
      ++run_.error_version;
    }
  }

 private:
  FitRun& run_;
  const fit::FitSetup& setup_;
};

void set_status(FitRun& run, JobProgress& progress, std::string status) {
  progress.set_status(status);
  std::lock_guard<std::mutex> lock(run.mutex);
  run.status = std::move(status);
}

// Holds the job between iterations while the run is paused (or asked to pause here).
void wait_while_paused(FitRun& run, const JobProgress& progress, int iteration) {
  if (run.pause_at.load() == iteration) run.paused = true;
  while (run.paused.load() && !progress.cancelled()) {
    run.at_pause = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  run.at_pause = false;
}

// The job: prepare (as the `fit` command does), then Adam with snapshots for the UI.
void run_fit_job(FitRun& run, const fit::FitJobOptions& job, JobProgress& progress) {
  set_status(run, progress, "reading the capture");
  const fit::FitSetup setup = fit::prepare_fit(job, [&](double f) {
    progress.set_fraction(0.1 * f);
    return !progress.cancelled();
  });
  FitSnapshots snapshots(run, setup);
  snapshots.publish(fit::param_to_strands(setup.initial), 0, true);
  set_status(run, progress, "fitting");
  fit::FitOptions options = job.solver;
  options.cancel = progress.cancel_flag();
  auto last_image = Clock::now();
  const fit::FitResult result =
      fit::run_fit(setup.problem, setup.initial, options, [&](const fit::FitProgress& p) {
        {
          std::lock_guard<std::mutex> lock(run.mutex);
          run.history.push_back(p.terms);
          run.seconds.push_back(p.seconds);
        }
        if (p.strands) {
          // The error image costs about as much as a few iterations: at most one a second.
          const bool image = Clock::now() - last_image > std::chrono::seconds(1) ||
                             run.pause_at.load() == p.iteration;
          if (image) last_image = Clock::now();
          snapshots.publish(*p.strands, p.iteration, image);
        }
        progress.set_fraction(0.1 + 0.9 * p.iteration / std::max(1, p.iterations));
        wait_while_paused(run, progress, p.iteration);
        return !progress.cancelled();
      });
  if (result.cancelled) throw std::runtime_error("cancelled");
  snapshots.publish(fit::param_to_strands(result.param), static_cast<int>(result.history.size()),
                    true);
  set_status(run, progress, "done");
}

}  // namespace

ViewSettings FitWorkspace::view_defaults() {
  ViewSettings s;
  s.show_cameras = true;
  s.show_guides = false;
  s.strand_color = StrandColorMode::Direction;
  return s;
}

FitWorkspace::FitWorkspace(WorkspaceHost& host) : host_(host) {}

fit::FitJobOptions FitWorkspace::job_options() const {
  fit::FitJobOptions job = state_.job;
  job.capture = host_.module_of<CaptureWorkspace>().state().folder;
  job.hair_mesh_data.reset();
  if (const Node* n = state_.hair_mesh_node ? host_.scene().find(state_.hair_mesh_node) : nullptr)
    if (n->kind == NodeKind::Mesh) job.hair_mesh_data = n->as<MeshData>();
  return job;
}

void FitWorkspace::start_fit() {
  if (state_.running) return;
  const fit::FitJobOptions job = job_options();
  if (job.capture.empty()) {
    post(Message::Warning, "Fit: open a capture folder first (File > Open capture...)");
    return;
  }
  auto run = std::make_shared<FitRun>();
  run->iterations = job.solver.iterations;
  run->error_view_request = state_.error_view;
  state_.run = run;
  state_.running = true;
  state_.preparing = true;
  state_.show_before = false;
  state_.initial.reset();
  state_.shown_version = 0;
  fit_job_ =
      host_.jobs().submit("Fit strands", [this, run, job](JobProgress& progress) -> JobCompletion {
        run_fit_job(*run, job, progress);
        return [this, run] {
          state_.running = false;
          finish_fit(*run);
        };
      });
}

void FitWorkspace::set_fit_paused(bool paused) {
  if (state_.run) state_.run->paused = paused;
}

void FitWorkspace::cancel_fit() {
  if (!state_.running) return;
  host_.jobs().cancel(fit_job_);
  if (state_.run) state_.run->paused = false;
}

std::vector<NodeId> FitWorkspace::referenced_nodes() const {
  std::vector<NodeId> ids;
  for (NodeId id : {state_.fit_node, state_.hair_mesh_node})
    if (id) ids.push_back(id);
  return ids;
}

void FitWorkspace::on_job_finished(const JobOutcome& outcome) {
  if (outcome.id != fit_job_ || !state_.running) return;
  if (outcome.cancelled || !outcome.error.empty()) {
    // Cancelled or failed: the strands stay at the last snapshot, as one undo step.
    state_.running = false;
    state_.preparing = false;
    if (state_.run) finish_fit(*state_.run);
  }
}

void FitWorkspace::finish_fit(const FitRun& run) {
  update_fit_strands();
  Scene& scene = host_.scene();
  UndoStack& undo = host_.undo();
  std::shared_ptr<const StrandSetData> latest;
  int iteration = 0;
  {
    std::lock_guard<std::mutex> lock(run.mutex);
    latest = run.latest;
    iteration = run.latest_iteration;
  }
  if (!latest || !scene.contains(state_.fit_node) || !state_.initial) return;
  // The run's snapshots were shown untracked; the result becomes one undo step from the start.
  undo.untracked([&] { scene.set_payload(state_.fit_node, state_.initial); });
  undo.begin("Fit strands");
  scene.set_payload(state_.fit_node, latest);
  undo.commit();
  char text[160];
  std::snprintf(text, sizeof(text), "Fit: %d iterations", iteration);
  std::string message = text;
  std::lock_guard<std::mutex> lock(run.mutex);
  if (!run.prf.empty() && run.prf.back().second.size() > 1) {
    std::snprintf(text, sizeof(text), ", F-score at 3 mm / 30 deg %.1f (from %.1f)",
                  100 * run.prf.back().second[1].f, 100 * run.prf.front().second[1].f);
    message += text;
  }
  post(Message::Info, message);
}

void FitWorkspace::tick(double, bool) {
  update_fit_strands();
}

void FitWorkspace::update_fit_strands() {
  const auto run = state_.run;
  if (!run) return;
  Scene& scene = host_.scene();
  UndoStack& undo = host_.undo();
  std::shared_ptr<const StrandSetData> latest;
  std::uint64_t version = 0;
  {
    std::lock_guard<std::mutex> lock(run->mutex);
    latest = run->latest;
    state_.initial = run->initial;
    version = run->latest_version;
    state_.has_ground_truth = !run->prf.empty();
  }
  if (!latest) return;
  state_.preparing = false;
  if (!state_.fit_node || !scene.contains(state_.fit_node) ||
      scene.find(state_.fit_node)->kind != NodeKind::StrandSet) {
    undo.begin("Start fit");
    for (NodeId id : scene.nodes_of_kind(NodeKind::StrandSet))
      if (scene.find(id)->visible) scene.set_visible(id, false);
    state_.fit_node = scene.add("Fit", state_.initial);
    undo.commit();
  }
  const auto shown = state_.show_before ? state_.initial : latest;
  const std::uint64_t key = state_.show_before ? 1 : version * 2;
  if (key == state_.shown_version) return;
  state_.shown_version = key;
  undo.untracked([&] { scene.set_payload(state_.fit_node, shown); });
}

void FitWorkspace::on_scene_replaced() {
  if (state_.running) host_.jobs().cancel(fit_job_);
  state_.running = state_.preparing = false;
  state_.run.reset();
  state_.fit_node = 0;
  state_.hair_mesh_node = 0;
  state_.initial.reset();
  state_.shown_version = 0;
  state_.has_ground_truth = false;
}

FitPanelContext FitWorkspace::panel_context() {
  return {host_.scene(), host_.engine(), host_.viewport(),
          state_,        *this,          host_.module_of<CaptureWorkspace>().state().folder};
}

void FitWorkspace::draw_panel(const Rect& rect) {
  FitPanelContext ctx = panel_context();
  draw_fit_view(ctx, rect);
}

void FitWorkspace::draw_viewport_overlay(const ViewportFrame& frame) {
  FitPanelContext ctx = panel_context();
  draw_fit_overlay(ctx, frame.origin, frame.width);
}

nlohmann::json FitWorkspace::save_state() const {
  const fit::FitOptions& o = state_.job.solver;
  const fit::InitOptions& i = state_.job.init_options;
  return {{"version", 1},
          {"iterations", o.iterations},
          {"strands", i.strands},
          {"init", fit::init_method_name(state_.job.init)},
          {"length", i.length},
          {"seed", i.seed},
          {"learning_rate", o.learning_rate},
          {"views_per_iteration", o.views_per_iteration},
          {"weights",
           {{"orientation", o.w_orientation},
            {"mask", o.w_mask},
            {"chamfer", o.w_chamfer},
            {"volume", o.w_volume},
            {"length", o.w_length},
            {"curvature", o.w_curvature}}}};
}

void FitWorkspace::load_state(const nlohmann::json& j) {
  if (j.value("version", 0) != 1) throw std::runtime_error("unknown version");
  fit::FitJobOptions job = state_.job;
  fit::FitOptions& o = job.solver;
  fit::InitOptions& i = job.init_options;
  const auto in = [](double v, double lo, double hi, const char* what) {
    if (!std::isfinite(v) || v < lo || v > hi)
      throw std::runtime_error(std::string(what) + " out of range");
    return v;
  };
  o.iterations = static_cast<int>(in(j.at("iterations").get<double>(), 1, 1e6, "iterations"));
  i.strands = static_cast<std::size_t>(in(j.at("strands").get<double>(), 1, 1e6, "strands"));
  if (!fit::parse_init_method(j.at("init").get<std::string>(), &job.init))
    throw std::runtime_error("unknown initialisation");
  i.length = static_cast<float>(in(j.at("length").get<double>(), 0.005, 2, "length"));
  i.seed = j.at("seed").get<std::uint64_t>();
  o.learning_rate = in(j.at("learning_rate").get<double>(), 1e-7, 1, "learning rate");
  o.views_per_iteration =
      static_cast<int>(in(j.at("views_per_iteration").get<double>(), 0, 1e5, "views"));
  const auto& w = j.at("weights");
  o.w_orientation = in(w.at("orientation").get<double>(), 0, 1e6, "weight");
  o.w_mask = in(w.at("mask").get<double>(), 0, 1e6, "weight");
  o.w_chamfer = in(w.at("chamfer").get<double>(), 0, 1e6, "weight");
  o.w_volume = in(w.at("volume").get<double>(), 0, 1e6, "weight");
  o.w_length = in(w.at("length").get<double>(), 0, 1e6, "weight");
  o.w_curvature = in(w.at("curvature").get<double>(), 0, 1e6, "weight");
  state_.job = std::move(job);
}

void FitWorkspace::reset_state() {
  state_.job = fit::FitJobOptions{};
}

}  // namespace ss
