#include "app/headless.hpp"

#include "core/scan/tof_capture_io.hpp"
#include "core/scan/tof_simulator.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "app/gui_frame.hpp"
#include "app/resources.hpp"
#include "app/studio.hpp"
#include "app/workspace_registry.hpp"
#include "app/workspaces/animate_workspace.hpp"
#include "app/workspaces/capture_workspace.hpp"
#include "app/workspaces/fit_workspace.hpp"
#include "app/workspaces/groom_workspace.hpp"
#include "app/workspaces/scan_workspace.hpp"
#include "core/io/atomic_file.hpp"
#include "render/gui_backend.hpp"
#include "render/offscreen/offscreen_context.hpp"
#include "render/scene_bounds.hpp"

namespace ss {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Frames rendered before reading pixels: ImGui hides auto-sized windows on their first frame.
constexpr int kWarmupFrames = 3;

void configure_view(Studio& studio, const SnapshotRequest& request) {
  studio.set_workspace(request.workspace);
  ViewSettings& settings = studio.viewport().settings[static_cast<int>(request.workspace)];
  if (request.strand_style) settings.strand_style = *request.strand_style;
  settings.mip_filter = request.mip_filter;
  studio.module<CaptureWorkspace>().state().image_view = request.image_view;
  studio.module<CaptureWorkspace>().state().toggles = request.layers;
  if (request.camera >= 0) {
    const Node* rig_node = studio.scene().first_of_kind(NodeKind::CameraRig);
    const auto rig = rig_node ? rig_node->as<CameraRigData>() : nullptr;
    if (!rig || request.camera >= static_cast<int>(rig->cameras.size()))
      throw std::runtime_error("--camera " + std::to_string(request.camera) + ": the scene has " +
                               std::to_string(rig ? rig->cameras.size() : 0) + " cameras");
    if (request.image_view)
      studio.module<CaptureWorkspace>().state().camera = request.camera;
    else
      studio.viewport().rig_camera = request.camera;
  } else if (request.orbit) {
    OrbitCamera& o = studio.viewport().orbit;
    constexpr float kRad = 3.14159265358979f / 180.f;
    o.target = scene_bounds(studio.scene(), true).center();
    if (!o.target.allFinite()) o.target.setZero();
    o.azimuth = request.orbit->x() * kRad;
    o.elevation = std::clamp(request.orbit->y() * kRad, -1.55f, 1.55f);
    o.distance = request.orbit->z();
  }
}

void start_bake(Studio& studio, const SnapshotRequest& request) {
  AnimateWorkspace& animate = studio.module<AnimateWorkspace>();
  AnimateViewState& st = animate.state();
  anim::MotionPreset preset;
  if (anim::parse_motion_preset(request.track, &preset)) {
    const std::size_t frames = st.preset.frames;
    st.preset = anim::motion_preset_params(preset);
    st.preset.frames = std::max(frames, static_cast<std::size_t>(*request.animate_frame) + 1);
    st.use_scene_track = false;
  } else {
    const std::size_t before = studio.messages().size();
    animate.import_pose_track(request.track);
    for (std::size_t i = before; i < studio.messages().size(); ++i)
      if (studio.messages()[i].level == Message::Error)
        throw std::runtime_error("--track " + request.track + ": " + studio.messages()[i].text +
                                 " (or give a preset: nod, shake, turn, walk)");
  }
  animate.bake_animation();
}

void show_baked_frame(Studio& studio, const SnapshotRequest& request) {
  AnimateWorkspace& animate = studio.module<AnimateWorkspace>();
  AnimateViewState& st = animate.state();
  if (!st.cache) {
    for (const Message& m : studio.messages())
      if (m.level == Message::Error) throw std::runtime_error(m.text);
    throw std::runtime_error("the animation could not be baked");
  }
  if (request.trails) {
    const int guides = static_cast<int>(st.cache->guide_offsets.size()) - 1;
    st.trail_guides.clear();
    for (int i = 0; i < std::min(12, guides); ++i) st.trail_guides.push_back(i * guides / 12);
  }
  animate.show_animation_frame(*request.animate_frame);
}

void check_scan_done(Studio& studio) {
  if (studio.module<ScanWorkspace>().state().result) return;
  for (const Message& m : studio.messages())
    if (m.level == Message::Error) throw std::runtime_error(m.text);
  throw std::runtime_error("the scan did not finish");
}

// Draws frames until the fit job waits in the pause after request.fit_iteration (or ends), so
// the snapshot shows the run mid-way: plots, table and strands of that iteration. The other
// jobs (none in a fit snapshot) are left to the caller's loop.
template <class Frame>
void wait_for_fit_pause(Studio& studio, const Frame& frame) {
  const auto run = studio.module<FitWorkspace>().state().run;
  while (studio.module<FitWorkspace>().busy() && !(run && run->at_pause.load())) {
    frame();
    studio.tick(0.0, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  studio.tick(0.0, false);
  if (!run || run->latest_iteration != run->pause_at.load()) {
    for (const Message& m : studio.messages())
      if (m.level == Message::Error) throw std::runtime_error(m.text);
    throw std::runtime_error("the fit stopped before iteration " +
                             std::to_string(run ? run->pause_at.load() : 0));
  }
}

// The scene the snapshot shows: a capture, a project, an empty scene (for a scan or imports
// alone) or a demo; then the requested imports.
void open_requested_scene(Studio& studio, const SnapshotRequest& request) {
  if (!request.capture.empty()) {
    std::string error;
    if (!studio.open_capture_now(request.capture, &error)) throw std::runtime_error(error);
    // What the studio lists in its Capture panel: files left out of the picture, said here.
    for (const std::string& problem : studio.module<CaptureWorkspace>().state().problems)
      std::cerr << "strand-studio snapshot: warning: " << problem << "\n";
  } else if (!request.project.empty()) {
    std::string error;
    if (!studio.open_project_now(request.project, &error)) throw std::runtime_error(error);
  } else if (!request.scan.empty() || (!request.imports.empty() && request.demo.empty())) {
    studio.new_scene();
  } else {
    studio.load_demo_now(request.demo.empty() ? "wavy" : request.demo);
  }
  for (const std::filesystem::path& file : request.imports) {
    std::string error;
    if (!studio.import_now(file, {}, 0, &error)) throw std::runtime_error(error);
  }
}

// The jobs whose results the snapshot shows: scan, maps, fibres, bake, fit, set scores.
void start_requested_jobs(Studio& studio, const SnapshotRequest& request) {
  if (!request.scan.empty()) {
    const std::size_t before = studio.messages().size();
    studio.module<ScanWorkspace>().open_scan_capture(request.scan);
    if (studio.module<ScanWorkspace>().state().folder.empty())
      throw std::runtime_error(studio.messages().size() > before ? studio.messages().back().text
                                                                 : "cannot open the scan");
    studio.module<ScanWorkspace>().state().options.max_refine_iterations = request.scan_iterations;
    studio.module<ScanWorkspace>().start_scan();
  }
  if (request.compute_maps) studio.module<CaptureWorkspace>().compute_orientation_maps();
  if (request.fibres) studio.module<GroomWorkspace>().generate_fibres();
  if (request.animate_frame) start_bake(studio, request);
  if (request.fit_iteration) {
    FitViewState& fit = studio.module<FitWorkspace>().state();
    fit.job.solver.iterations = 2 * *request.fit_iteration;
    fit.job.init_options.strands = request.fit_strands;
    fit.job.solver.snapshot_every = 1;
    studio.module<FitWorkspace>().start_fit();
    if (!fit.run)
      throw std::runtime_error("--fit-iteration needs a capture folder (--capture DIR)");
    fit.run->pause_at = *request.fit_iteration;
  }
  if (request.score_sets) {
    FitWorkspace& fit = studio.module<FitWorkspace>();
    fit.state().compared = studio.scene().nodes_of_kind(NodeKind::StrandSet);
    fit.score_sets();
    if (!fit.state().scoring)
      throw std::runtime_error("--score-sets needs a capture folder and strand sets to score");
  }
}

}  // namespace

Image8 render_snapshot(const SnapshotRequest& request, SnapshotTimings* timings) {
  const auto start = Clock::now();
  if (request.width < 16 || request.height < 16 || request.width > 8192 || request.height > 8192)
    throw std::runtime_error("--size must be between 16x16 and 8192x8192");
  auto context = create_offscreen_context(request.width, request.height);
  ImGuiContext* gui = create_gui_context();
  struct GuiGuard {
    ImGuiContext* gui;
    bool backend = false;
    ~GuiGuard() {
      if (backend) gui_backend_shutdown();
      ImGui::DestroyContext(gui);
    }
  } guard{gui};
  if (!gui_backend_init()) throw std::runtime_error("the ImGui OpenGL3 backend failed to start");
  guard.backend = true;
  auto engine = create_gl_engine(resource_dir() / "shaders");
  const double context_ms = ms_since(start);

  const auto scene_start = Clock::now();
  Studio studio(*engine, StudioOptions{});
  open_requested_scene(studio, request);
  configure_view(studio, request);
  start_requested_jobs(studio, request);
  const double scene_ms = ms_since(scene_start);

  const auto render_start = Clock::now();
  Image8 image;
  if (request.ui) {
    ImGuiIO& io = ImGui::GetIO();
    auto frame = [&] {
      io.DisplaySize =
          ImVec2(static_cast<float>(request.width), static_cast<float>(request.height));
      io.DeltaTime = 1.f / 60.f;
      gui_backend_new_frame();
      ImGui::NewFrame();
      studio.build_ui();
      ImGui::Render();
      gui_backend_render(ImGui::GetDrawData(), request.width, request.height);
    };
    // Jobs the view starts (orientation maps, the camera picture) finish before the picture
    // is taken, so a snapshot shows their result.
    if (request.fit_iteration) wait_for_fit_pause(studio, frame);
    // A paused fit keeps its job: it is the only job of a fit snapshot.
    while (!request.fit_iteration) {
      frame();
      studio.tick(0.0, false);
      if (studio.jobs().idle() && !studio.workspaces_busy()) break;
      studio.jobs().wait_all();
    }
    if (request.animate_frame) show_baked_frame(studio, request);
    if (!request.scan.empty()) check_scan_done(studio);
    for (int i = 0; i < kWarmupFrames; ++i) frame();
    image = read_default_framebuffer(request.width, request.height);
    if (request.fit_iteration) studio.module<FitWorkspace>().cancel_fit();
  } else {
    if (request.fit_iteration) wait_for_fit_pause(studio, [] {});
    while (!request.fit_iteration) {
      studio.tick(0.0, false);
      if (studio.jobs().idle() && !studio.workspaces_busy()) break;
      studio.jobs().wait_all();
    }
    if (request.animate_frame) show_baked_frame(studio, request);
    if (!request.scan.empty()) check_scan_done(studio);
    studio.render_viewport(request.width, request.height);
    image = engine->read_pixels();
  }
  if (timings) {
    timings->context_ms = context_ms;
    timings->scene_ms = scene_ms;
    timings->render_ms = ms_since(render_start);
    timings->total_ms = ms_since(start);
    timings->renderer = context->description();
  }
  engine.reset();
  return image;
}

int run_headless_demo(const std::filesystem::path& out_dir, const std::string& preset, int width,
                      int height) {
  try {
    std::filesystem::create_directories(out_dir);
    nlohmann::json report;
    report["preset"] = preset;
    report["size"] = {width, height};
    std::string table;
    for (Workspace w : all_workspaces()) {
      SnapshotRequest request;
      request.demo = preset;
      request.workspace = w;
      request.width = width;
      request.height = height;
      if (w == Workspace::Animate) {
        request.animate_frame = 45;
        request.trails = true;
      }
      if (w == Workspace::Scan) {
        // A short simulated time-of-flight capture of the demo's hairstyle, scanned.
        scan::TofSimOptions o;
        o.views = 8;
        o.frames = 10;
        synthetic::parse_hair_preset(preset, &o.style);
        request.scan = out_dir / "tof-capture";
        scan::write_tof_capture(scan::simulate_tof_capture(o), request.scan);
        request.scan_iterations = 4;
      }
      SnapshotTimings t;
      const Image8 image = render_snapshot(request, &t);
      const auto file = out_dir / (std::string(workspace_id(w)) + ".png");
      write_png(file, image);
      report["renderer"] = t.renderer;
      report["snapshots"][workspace_id(w)] = {{"file", file.filename().string()},
                                              {"context_ms", t.context_ms},
                                              {"scene_ms", t.scene_ms},
                                              {"render_ms", t.render_ms},
                                              {"total_ms", t.total_ms}};
      char row[256];
      std::snprintf(row, sizeof(row), "| %s | %s | %.0f | %.0f | %.0f | %.0f |\n",
                    workspace_name(w), file.filename().string().c_str(), t.context_ms, t.scene_ms,
                    t.render_ms, t.total_ms);
      table += row;
      std::cout << "wrote " << file.string() << " (" << std::lround(t.total_ms) << " ms)\n";
    }
    std::string md = "# Strand Studio headless demo\n\nDemo style: " + preset + ", " +
                     std::to_string(width) + "x" + std::to_string(height) +
                     ", renderer: " + report["renderer"].get<std::string>() +
                     "\n\n| workspace | file | context ms | scene ms | render ms | total ms |\n"
                     "|---|---|---|---|---|---|\n" +
                     table;
    write_file_atomic(out_dir / "report.md", md);
    write_file_atomic(out_dir / "report.json", report.dump(2) + "\n");
    std::cout << "report: " << (out_dir / "report.md").string() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "strand-studio demo: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace ss
