// The Studio's Fit work: the strand fit of the open capture folder as a job (read the folder,
// build the problem, initialise, run Adam), with pause, resume and cancel between iterations,
// snapshots of the strands and of one view's orientation error, and P/R/F against the capture's
// ground truth while it runs.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "app/studio.hpp"
#include "core/capture/capture_composite.hpp"
#include "core/fit/fit_capture.hpp"
#include "core/io/strand_file.hpp"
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

}  // namespace

void Studio::start_fit() {
  if (fit_.running) return;
  if (capture_.folder.empty()) {
    post(Message::Warning, "Fit: open a capture folder first (File > Open capture...)");
    return;
  }
  auto run = std::make_shared<FitRun>();
  run->iterations = fit_.options.iterations;
  run->error_view_request = fit_.error_view;
  fit_.run = run;
  fit_.running = true;
  fit_.preparing = true;
  fit_.show_before = false;
  fit_.initial.reset();
  fit_.shown_version = 0;
  const std::filesystem::path folder = capture_.folder;
  const fit::FitOptions options = fit_.options;
  const fit::InitOptions init = fit_.init;
  const bool grow = fit_.grow;
  fit_job_ = jobs_.submit(
      "Fit strands",
      [this, run, folder, options, init, grow](JobProgress& progress) -> JobCompletion {
        progress.set_status("reading the capture");
        const auto set_status = [&](std::string s) {
          std::lock_guard<std::mutex> lock(run->mutex);
          run->status = std::move(s);
        };
        set_status("reading the capture");
        const fit::FitCapture capture = fit::load_fit_capture(folder, {}, [&](double f) {
          progress.set_fraction(0.1 * f);
          return !progress.cancelled();
        });
        set_status("building the problem");
        progress.set_status("building the problem");
        const fit::FitProblem problem = fit::build_fit_problem(capture.views, *capture.head);
        std::optional<StrandSetData> truth;
        if (!capture.ground_truth.empty()) {
          StrandImportOptions as_stored;
          as_stored.scale = 1.f;
          as_stored.up = 'y';
          truth = read_strands(capture.ground_truth, as_stored);
        }
        set_status("initialising");
        const fit::StrandParam initial = grow ? fit::init_grow(problem, *capture.head, init)
                                              : fit::init_groom(*capture.head, init);
        auto snapshot = [&](const StrandSetData& strands, int iteration, bool with_image) {
          auto copy = std::make_shared<const StrandSetData>(strands);
          std::vector<PrfScore> scores;
          if (truth) scores = strand_prf(*copy, *truth);
          Image8 image;
          double mean = 0;
          const int view = std::clamp(run->error_view_request.load(), 0,
                                      static_cast<int>(problem.views.size()) - 1);
          if (with_image)
            image = error_heat_image(problem.views[static_cast<std::size_t>(view)], *copy,
                                     capture.head.get(), &mean);
          std::lock_guard<std::mutex> lock(run->mutex);
          run->latest = copy;
          if (iteration == 0) run->initial = copy;
          run->latest_iteration = iteration;
          ++run->latest_version;
          if (truth) run->prf.emplace_back(iteration, std::move(scores));
          if (with_image) {
            run->error_image = std::move(image);
            run->error_view = view;
            run->error_mean_degrees = mean;
            ++run->error_version;
          }
        };
        snapshot(fit::param_to_strands(initial), 0, true);
        set_status("fitting");
        progress.set_status("fitting");
        fit::FitOptions cancellable = options;
        cancellable.cancel = progress.cancel_flag();
        auto last_image = Clock::now();
        const fit::FitResult result =
            fit::run_fit(problem, initial, cancellable, [&](const fit::FitProgress& p) {
              {
                std::lock_guard<std::mutex> lock(run->mutex);
                run->history.push_back(p.terms);
                run->seconds.push_back(p.seconds);
              }
              if (p.strands) {
                // The error image costs about as much as a few iterations: at most one a second.
                const bool image = Clock::now() - last_image > std::chrono::seconds(1) ||
                                   run->pause_at.load() == p.iteration;
                if (image) last_image = Clock::now();
                snapshot(*p.strands, p.iteration, image);
              }
              progress.set_fraction(0.1 + 0.9 * p.iteration / std::max(1, p.iterations));
              if (run->pause_at.load() == p.iteration) run->paused = true;
              while (run->paused.load() && !progress.cancelled()) {
                run->at_pause = true;
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
              }
              run->at_pause = false;
              return !progress.cancelled();
            });
        if (result.cancelled) throw std::runtime_error("cancelled");
        snapshot(fit::param_to_strands(result.param), static_cast<int>(result.history.size()),
                 true);
        set_status("done");
        return [this, run] {
          fit_.running = false;
          finish_fit(*run);
        };
      });
}

void Studio::set_fit_paused(bool paused) {
  if (fit_.run) fit_.run->paused = paused;
}

void Studio::cancel_fit() {
  if (!fit_.running) return;
  jobs_.cancel(fit_job_);
  if (fit_.run) fit_.run->paused = false;
}

void Studio::finish_fit(const FitRun& run) {
  update_fit_strands();
  std::shared_ptr<const StrandSetData> latest;
  int iteration = 0;
  {
    std::lock_guard<std::mutex> lock(run.mutex);
    latest = run.latest;
    iteration = run.latest_iteration;
  }
  if (!latest || !scene_.contains(fit_.fit_node) || !fit_.initial) return;
  // The run's snapshots were shown untracked; the result becomes one undo step from the start.
  undo_.untracked([&] { scene_.set_payload(fit_.fit_node, fit_.initial); });
  undo_.begin("Fit strands");
  scene_.set_payload(fit_.fit_node, latest);
  undo_.commit();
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

void Studio::update_fit_strands() {
  const auto run = fit_.run;
  if (!run) return;
  std::shared_ptr<const StrandSetData> latest;
  std::uint64_t version = 0;
  {
    std::lock_guard<std::mutex> lock(run->mutex);
    latest = run->latest;
    fit_.initial = run->initial;
    version = run->latest_version;
    fit_.has_ground_truth = !run->prf.empty();
  }
  if (!latest) return;
  fit_.preparing = false;
  if (!fit_.fit_node || !scene_.contains(fit_.fit_node) ||
      scene_.find(fit_.fit_node)->kind != NodeKind::StrandSet) {
    undo_.begin("Start fit");
    for (NodeId id : scene_.nodes_of_kind(NodeKind::StrandSet))
      if (scene_.find(id)->visible) scene_.set_visible(id, false);
    fit_.fit_node = scene_.add("Fit", fit_.initial);
    undo_.commit();
  }
  const auto shown = fit_.show_before ? fit_.initial : latest;
  const std::uint64_t key = fit_.show_before ? 1 : version * 2;
  if (key == fit_.shown_version) return;
  fit_.shown_version = key;
  undo_.untracked([&] { scene_.set_payload(fit_.fit_node, shown); });
}

}  // namespace ss
