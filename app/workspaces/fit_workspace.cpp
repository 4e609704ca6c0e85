#include "app/workspaces/fit_workspace.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "app/workspaces/capture_workspace.hpp"
#include "core/fit/fit_scores.hpp"
#include "core/scene/world_space.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

using Clock = std::chrono::steady_clock;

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
      image = fit::orientation_error_image(setup_.problem.views[static_cast<std::size_t>(view)],
                                           *copy, setup_.head.get(), &mean);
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

namespace {

// A copy of node `id`'s payload in world coordinates (its parents' transforms applied), or the
// payload itself when they are none; null for a node of another kind.
std::shared_ptr<const MeshData> world_mesh(const Scene& scene, NodeId id) {
  const Node* n = scene.find(id);
  if (!n || n->kind != NodeKind::Mesh) return nullptr;
  const Eigen::Matrix4f m = scene.world_matrix(id);
  if (m.isIdentity()) return n->as<MeshData>();
  return std::make_shared<MeshData>(mesh_in_world(*n->as<MeshData>(), m));
}

std::shared_ptr<const StrandSetData> world_strands(const Scene& scene, NodeId id) {
  const Node* n = scene.find(id);
  if (!n || n->kind != NodeKind::StrandSet) return nullptr;
  const Eigen::Matrix4f m = scene.world_matrix(id);
  if (m.isIdentity()) return n->as<StrandSetData>();
  return std::make_shared<StrandSetData>(strands_in_world(*n->as<StrandSetData>(), m));
}

// The set drawn in one colour: every point's stored colour set to `color`.
std::shared_ptr<const StrandSetData> colored(const StrandSetData& strands,
                                             const Eigen::Vector3f& color) {
  auto out = std::make_shared<StrandSetData>(strands);
  out->colors.resize(out->positions.rows(), 3);
  out->colors.rowwise() = color.transpose();
  return out;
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
  if (state_.hair_mesh_node) job.hair_mesh_data = world_mesh(host_.scene(), state_.hair_mesh_node);
  job.head_mesh_data.reset();
  if (state_.head_node) job.head_mesh_data = world_mesh(host_.scene(), state_.head_node);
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
  for (NodeId id : {state_.fit_node, state_.hair_mesh_node, state_.head_node})
    if (id) ids.push_back(id);
  for (NodeId id : state_.compared) ids.push_back(id);
  return ids;
}

void FitWorkspace::on_job_finished(const JobOutcome& outcome) {
  // A failed or cancelled head or score job ran no completion (the studio posts its error).
  if (outcome.id == head_job_) state_.finding_head = false;
  if (outcome.id == score_job_) state_.scoring = false;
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
  update_display();
}

void FitWorkspace::find_head() {
  const std::filesystem::path folder = host_.module_of<CaptureWorkspace>().state().folder;
  if (folder.empty()) {
    post(Message::Warning, "Fit: open a capture folder first (File > Open capture...)");
    return;
  }
  if (state_.finding_head) return;
  fit::CaptureHeadRequest request;
  const NodeId node = state_.head_node;
  if (node) request.mesh = world_mesh(host_.scene(), node);
  state_.finding_head = true;
  head_job_ = host_.jobs().submit(
      node ? "Align head to capture" : "Find head",
      [this, folder, request, node](JobProgress& progress) -> JobCompletion {
        auto head =
            std::make_shared<fit::CaptureHead>(fit::find_capture_head(folder, request, &progress));
        return [this, head, node] {
          state_.finding_head = false;
          place_head(*head, node);
        };
      });
}

void FitWorkspace::place_head(const fit::CaptureHead& head, NodeId replaced) {
  Scene& scene = host_.scene();
  UndoStack& undo = host_.undo();
  std::shared_ptr<const MeshData> mesh = head.head;
  if (replaced && scene.contains(replaced)) {
    // The result is in world coordinates: the node moves to the root with no transform.
    undo.begin("Align head to capture");
    scene.set_parent(replaced, 0);
    scene.set_transform(replaced, Transform{});
    scene.set_payload(replaced, mesh);
    undo.commit();
  } else {
    undo.begin("Find head");
    state_.head_node = scene.add("Head (capture)", mesh);
    undo.commit();
  }
  post(Message::Info, "Head: " + head.method);
  for (const std::string& note : head.notes) post(Message::Info, "Head: " + note);
}

void FitWorkspace::score_sets() {
  if (state_.scoring) return;
  fit::FitJobOptions job = job_options();
  if (job.capture.empty()) {
    post(Message::Warning, "Fit: open a capture folder first (File > Open capture...)");
    return;
  }
  std::vector<FitSetScore> sets;
  std::vector<std::shared_ptr<const StrandSetData>> strands;
  for (NodeId id : state_.compared)
    if (auto s = world_strands(host_.scene(), id)) {
      sets.push_back({id, host_.scene().find(id)->name, {}, 0});
      strands.push_back(std::move(s));
    }
  if (sets.empty()) return;
  job.init = fit::InitMethod::Groom;  // the problem alone is needed: the cheapest start
  job.init_options.strands = 1;
  const int view = state_.error_view;
  state_.scoring = true;
  score_job_ = host_.jobs().submit(
      "Score strand sets",
      [this, job, sets, strands, view](JobProgress& progress) mutable -> JobCompletion {
        const fit::FitSetup setup = fit::prepare_fit(job, [&](double f) {
          progress.set_fraction(0.5 * f);
          return !progress.cancelled();
        });
        const bool has_truth = setup.truth.has_value();
        for (std::size_t i = 0; i < sets.size(); ++i) {
          throw_if_cancelled(&progress);
          sets[i].score = fit::score_strand_set(setup, *strands[i], view);
          progress.set_fraction(0.5 + 0.5 * (i + 1) / sets.size());
        }
        return [this, has_truth, sets = std::move(sets)]() mutable {
          state_.scoring = false;
          if (!has_truth) post(Message::Warning, "Fit: the capture has no ground truth for P/R/F");
          for (FitSetScore& s : sets) s.image_version = ++display_version_;
          state_.scores = std::move(sets);
        };
      });
}

void FitWorkspace::update_display() {
  const Scene& scene = host_.scene();
  std::erase_if(state_.compared, [&](NodeId id) { return !scene.contains(id); });
  if (!state_.color_by_set || state_.compared.empty()) {
    if (display_) display_.reset(), ++display_version_;
    return;
  }
  if (display_ && display_sets_ == state_.compared && display_scene_version_ == scene.version())
    return;
  auto display = std::make_shared<Scene>(scene);
  display->set_observer(nullptr);
  for (std::size_t i = 0; i < state_.compared.size(); ++i) {
    const Node* n = display->find(state_.compared[i]);
    if (!n || n->kind != NodeKind::StrandSet) continue;
    display->set_payload(state_.compared[i],
                         colored(*n->as<StrandSetData>(), compared_set_color(i)));
    display->set_visible(state_.compared[i], true);
  }
  display_ = std::move(display);
  display_sets_ = state_.compared;
  display_scene_version_ = scene.version();
  ++display_version_;
}

void FitWorkspace::adjust_view_settings(ViewSettings& settings) const {
  if (display_) settings.strand_color = StrandColorMode::Stored;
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
  // Their completions would put a head or scores of the old scene into the new one.
  if (state_.finding_head) host_.jobs().cancel(head_job_);
  if (state_.scoring) host_.jobs().cancel(score_job_);
  state_.running = state_.preparing = false;
  state_.run.reset();
  state_.fit_node = 0;
  state_.hair_mesh_node = 0;
  state_.head_node = 0;
  state_.compared.clear();
  state_.scores.clear();
  state_.finding_head = state_.scoring = false;
  display_.reset();
  ++display_version_;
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
