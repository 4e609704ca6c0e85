// Animate workspace: the head-motion track (presets or an imported track), the dynamics options,
// the bake with its memory budget, the playback timeline, motion trails and export.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "panels/animate_panel.hpp"
#include "panels/panels.hpp"

namespace ss {

namespace {

constexpr float kDegrees = 57.2957795f;

void motion_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  const Node* scene_track = ctx.scene.first_of_kind(NodeKind::PoseTrack);
  int source = st.use_scene_track ? 1 : 0;
  ImGui::RadioButton("Preset", &source, 0);
  ImGui::SameLine();
  if (!scene_track) ImGui::BeginDisabled();
  ImGui::RadioButton("Scene track", &source, 1);
  if (!scene_track) ImGui::EndDisabled();
  st.use_scene_track = source == 1 && scene_track;
  same_line_if_room("Import track...");
  if (ImGui::SmallButton("Import track...")) {
    AnimateCommands& commands = ctx.commands;
    open_file_dialog(
        ctx.file_dialog, "Import pose track (.json, .csv, .gltf, .glb)", false, "",
        [&commands](const std::filesystem::path& p) { commands.import_pose_track(p); });
  }
  if (st.use_scene_track) {
    if (const auto t = scene_track->as<PoseTrackData>())
      ImGui::Text("%s: %zu frames at %.1f fps", scene_track->name.c_str(), t->frame_count(),
                  t->frames_per_second);
    return;
  }
  anim::MotionPresetParams& p = st.preset;
  int preset = static_cast<int>(p.preset);
  const char* names[] = {"nod", "shake", "turn", "walk"};
  if (ImGui::Combo("Motion", &preset, names, 4)) {
    const anim::MotionPresetParams defaults =
        anim::motion_preset_params(static_cast<anim::MotionPreset>(preset));
    p.preset = defaults.preset;
    p.amplitude = defaults.amplitude;
    p.frequency = defaults.frequency;
  }
  if (p.preset == anim::MotionPreset::Walk) {
    float cm = p.amplitude * 100.f;
    if (ImGui::SliderFloat("Bob (cm)", &cm, 0.f, 10.f, "%.1f")) p.amplitude = cm / 100.f;
  } else {
    float deg = p.amplitude * kDegrees;
    if (ImGui::SliderFloat("Amplitude (deg)", &deg, 0.f, 90.f, "%.0f"))
      p.amplitude = deg / kDegrees;
  }
  ImGui::SliderFloat("Frequency (Hz)", &p.frequency, 0.1f, 4.f, "%.2f");
  float seconds = static_cast<float>(static_cast<double>(p.frames) / p.frames_per_second);
  if (ImGui::SliderFloat("Duration (s)", &seconds, 0.2f, 20.f, "%.1f"))
    p.frames = static_cast<std::size_t>(std::max(1.0, std::round(seconds * p.frames_per_second)));
  float fps = static_cast<float>(p.frames_per_second);
  if (ImGui::SliderFloat("Rate (fps)", &fps, 12.f, 120.f, "%.0f")) {
    p.frames = static_cast<std::size_t>(std::max(1.f, std::round(seconds * fps)));
    p.frames_per_second = fps;
  }
  ImGui::SliderFloat("Ease in (s)", &p.ease_in, 0.f, 2.f, "%.2f");
}

void driver_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  dynamics::HairAnimationOptions& o = st.options;
  int driver = static_cast<int>(o.driver);
  const char* drivers[] = {"simulate", "learned", "rigid"};
  if (ImGui::Combo("Guides", &driver, drivers, 3)) {
    const auto chosen = static_cast<dynamics::GuideDriver>(driver);
    if (chosen != dynamics::GuideDriver::Learned || st.model) o.driver = chosen;
  }
  if (st.training) ImGui::BeginDisabled();
  if (ImGui::Button("Train model")) ctx.commands.train_inertial_model();
  if (st.training) ImGui::EndDisabled();
  ImGui::SameLine();
  AnimateCommands& commands = ctx.commands;
  if (ImGui::Button("Load..."))
    open_file_dialog(
        ctx.file_dialog, "Load an inertial model", false, "",
        [&commands](const std::filesystem::path& p) { commands.load_inertial_model(p); });
  ImGui::SameLine();
  if (!st.model) ImGui::BeginDisabled();
  if (ImGui::Button("Save..."))
    open_file_dialog(
        ctx.file_dialog, "Save the inertial model", true, ".ssnn",
        [&commands](const std::filesystem::path& p) { commands.save_inertial_model(p); });
  if (!st.model) ImGui::EndDisabled();
  for (const JobInfo& job : ctx.jobs.active())
    if (job.name == "Train inertial model") {
      ImGui::ProgressBar(static_cast<float>(job.fraction), ImVec2(-1, 0),
                         job.status.empty() ? nullptr : job.status.c_str());
      if (ImGui::SmallButton("Cancel##train")) ctx.jobs.cancel(job.id);
    }
  if (st.model) ImGui::TextWrapped("Model: %s", st.model_source.c_str());
  if (st.model_report) {
    const dynamics::InertialReport& r = *st.model_report;
    ImGui::Text("held out: %.1f mm (rigid %.1f mm)", r.held_out.learned_mean_m * 1e3,
                r.held_out.rigid_mean_m * 1e3);
    ImGui::Text("%.1f ms/frame (simulator %.1f)", r.learned_ms_per_frame, r.simulator_ms_per_frame);
  }
}

void dynamics_section(AnimatePanelContext& ctx) {
  dynamics::HairAnimationOptions& o = ctx.animate.options;
  int guides = static_cast<int>(o.guide_count);
  if (ImGui::InputInt("Guides", &guides, 100, 1000))
    o.guide_count = static_cast<std::size_t>(std::clamp(guides, 1, 100000));
  ImGui::SliderInt("Substeps", &o.dynamics.substeps, 1, 16);
  ImGui::SliderFloat("Damping (1/s)", &o.dynamics.damping, 0.f, 10.f, "%.2f");
  ImGui::SliderFloat("Global shape root", &o.dynamics.global_shape.root, 0.f, 100.f, "%.1f");
  ImGui::SliderFloat("Global shape tip", &o.dynamics.global_shape.tip, 0.f, 100.f, "%.1f");
  ImGui::SliderFloat("Local shape root", &o.dynamics.local_shape.root, 0.f, 500.f, "%.0f");
  ImGui::SliderFloat("Local shape tip", &o.dynamics.local_shape.tip, 0.f, 500.f, "%.0f");
  ImGui::SliderFloat("Friction", &o.dynamics.friction, 0.f, 1.f, "%.2f");
  ImGui::Checkbox("Followers collide", &o.follow.collide);
  float settle = static_cast<float>(o.settle_seconds);
  if (ImGui::SliderFloat("Settle (s)", &settle, 0.f, 3.f, "%.2f")) o.settle_seconds = settle;
}

void bake_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  ImGui::SliderInt("Budget (MiB)", &st.budget_mib, 16, 8192);
  if (st.baking) ImGui::BeginDisabled();
  if (ImGui::Button("Bake")) ctx.commands.bake_animation();
  if (st.baking) ImGui::EndDisabled();
  for (const JobInfo& job : ctx.jobs.active())
    if (job.name == "Bake animation" || job.name == "Export animation") {
      ImGui::SameLine();
      ImGui::ProgressBar(static_cast<float>(job.fraction), ImVec2(140, 0),
                         job.status.empty() ? nullptr : job.status.c_str());
      ImGui::SameLine();
      if (ImGui::SmallButton("Cancel")) ctx.jobs.cancel(job.id);
    }
  const auto& c = st.cache;
  if (!c) {
    ImGui::TextDisabled("Not baked yet.");
    return;
  }
  if (st.stale) ImGui::TextColored(ImVec4(1, 0.7f, 0.3f, 1), "The hairstyle changed: bake again.");
  ImGui::TextWrapped("%s", c->source_note.c_str());
  ImGui::Text("%zu frames, %zu held in full (%.0f of %.0f MiB)", c->frame_count(), c->cached_frames,
              static_cast<double>(c->cached_bytes) / (1 << 20),
              static_cast<double>(c->budget_bytes) / (1 << 20));
  const dynamics::StageTimes& t = c->mean_times;
  ImGui::Text("%.2f ms per frame: roots %.2f, guides %.2f, collisions %.2f, follow %.2f",
              c->ms_per_frame, t.root_transform_ms, t.guide_sim_ms, t.collisions_ms, t.follow_ms);
  ImGui::Text("segment length error %.1e, penetration %.1f mm",
              c->measures.max_segment_length_error, c->measures.max_penetration_m * 1e3);
}

void timeline_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  const auto& c = st.cache;
  const int count = c && !st.stale ? static_cast<int>(c->frame_count()) : 0;
  if (count == 0) ImGui::BeginDisabled();
  if (ImGui::Button("|<")) st.frame = 0, st.playing = false;
  ImGui::SameLine();
  if (ImGui::Button("<")) st.frame = std::max(0.0, std::floor(st.frame) - 1), st.playing = false;
  ImGui::SameLine();
  if (ImGui::Button(st.playing ? "Pause" : "Play")) {
    if (!st.playing && !st.loop && st.frame >= count - 1) st.frame = 0;
    st.playing = !st.playing;
  }
  ImGui::SameLine();
  if (ImGui::Button(">"))
    st.frame = std::min<double>(count - 1, std::floor(st.frame) + 1), st.playing = false;
  ImGui::SameLine();
  if (ImGui::Button(">|")) st.frame = std::max(0, count - 1), st.playing = false;
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &st.loop);
  int frame = static_cast<int>(std::floor(st.frame));
  if (ImGui::SliderInt("Frame", &frame, 0, std::max(0, count - 1))) st.frame = frame;
  const double fps = c ? c->frames_per_second : 30.0;
  ImGui::SliderFloat("Playback (fps)", &st.playback_fps, 0.f, 120.f,
                     st.playback_fps > 0 ? "%.0f" : "track rate");
  ImGui::Text("frame %d / %d   t = %.2f s", frame, std::max(0, count - 1), frame / fps);
  if (count == 0) ImGui::EndDisabled();
}

void trails_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  ImGui::Checkbox("Show trails", &st.show_trails);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(100);
  ImGui::SliderInt("Frames##trail", &st.trail_frames, 2, 240);
  const int guides =
      st.cache ? static_cast<int>(st.cache->guides.empty() ? 0 : st.cache->guide_offsets.size() - 1)
               : 0;
  int& add = st.trail_pick;
  ImGui::SetNextItemWidth(100);
  ImGui::InputInt("##trail guide", &add);
  add = std::clamp(add, 0, std::max(0, guides - 1));
  same_line_if_room("Add guide");
  if (ImGui::SmallButton("Add guide") && guides > 0 &&
      std::find(st.trail_guides.begin(), st.trail_guides.end(), add) == st.trail_guides.end())
    st.trail_guides.push_back(add);
  same_line_if_room("Spread 12");
  if (ImGui::SmallButton("Spread 12") && guides > 0) {
    st.trail_guides.clear();
    for (int i = 0; i < std::min(12, guides); ++i) st.trail_guides.push_back(i * guides / 12);
  }
  same_line_if_room("Clear");
  if (ImGui::SmallButton("Clear")) st.trail_guides.clear();
  if (!st.trail_guides.empty()) ImGui::TextDisabled("%zu guides trailed", st.trail_guides.size());
}

void export_section(AnimatePanelContext& ctx) {
  AnimateViewState& st = ctx.animate;
  const bool ready = st.cache && !st.stale && !st.exporting;
  if (!ready) ImGui::BeginDisabled();
  AnimateCommands& commands = ctx.commands;
  for (const char* format : {"hair", "ply"}) {
    char label[48];
    std::snprintf(label, sizeof(label), "Export .%s frames...", format);
    if (ImGui::Button(label)) {
      const std::string f = format;
      open_folder_dialog(
          ctx.file_dialog, "Export frames to a folder",
          [&commands, f](const std::filesystem::path& p) { commands.export_animation(p, f); });
    }
    ImGui::SameLine();
  }
  ImGui::NewLine();
  for (const char* format : {"scene", "scene-all"}) {
    const bool all = std::string(format) == "scene-all";
    if (ImGui::Button(all ? "Export animation, all strands..." : "Export animation, guides...")) {
      const std::string f = format;
      open_export_file_dialog(
          ctx.file_dialog, "Export the animation (.glb, .gltf or .usda)",
          [&commands, f](const std::filesystem::path& p) { commands.export_animation(p, f); });
    }
  }
  ImGui::TextDisabled("Head motion animated; strands a flipbook (glTF) or time samples (USD).");
  if (!ready) ImGui::EndDisabled();
}

}  // namespace

void draw_animate_view(AnimatePanelContext& ctx, const Rect& rect) {
  begin_workspace_panel("Animate", rect);
  // Room for the labels on the right of the narrow panel.
  if (ImGui::CollapsingHeader("Head motion", ImGuiTreeNodeFlags_DefaultOpen)) motion_section(ctx);
  if (ImGui::CollapsingHeader("Dynamics")) dynamics_section(ctx);
  if (ImGui::CollapsingHeader("Learned inertia")) driver_section(ctx);
  if (ImGui::CollapsingHeader("Bake", ImGuiTreeNodeFlags_DefaultOpen)) bake_section(ctx);
  if (ImGui::CollapsingHeader("Timeline", ImGuiTreeNodeFlags_DefaultOpen)) timeline_section(ctx);
  if (ImGui::CollapsingHeader("Motion trails", ImGuiTreeNodeFlags_DefaultOpen)) trails_section(ctx);
  if (ImGui::CollapsingHeader("Export")) export_section(ctx);
  end_workspace_panel();
}

void draw_animate_overlay(AnimatePanelContext& ctx, const ViewCamera& camera, ImVec2 origin) {
  const AnimateViewState& st = ctx.animate;
  const auto& c = st.cache;
  if (!st.show_trails || !c || st.stale || st.trail_guides.empty() || st.shown_frame < 0) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const int last = st.shown_frame, first = std::max(0, last - st.trail_frames + 1);
  const std::size_t guides = c->guide_offsets.size() - 1;
  for (std::size_t k = 0; k < st.trail_guides.size(); ++k) {
    const auto g = static_cast<std::size_t>(st.trail_guides[k]);
    if (g >= guides) continue;
    const std::uint32_t tip = c->guide_offsets[g + 1] - 1;
    const float hue = static_cast<float>(k) / static_cast<float>(st.trail_guides.size());
    float r, gr, b;
    ImGui::ColorConvertHSVtoRGB(hue, 0.8f, 1.f, r, gr, b);
    ImVec2 previous;
    for (int f = first; f <= last; ++f) {
      const Eigen::Vector3f world = c->poses[static_cast<std::size_t>(f)].apply(
          c->guides[static_cast<std::size_t>(f)].row(tip).transpose());
      const Eigen::Vector3f s = camera.project(world);
      const ImVec2 p(origin.x + s.x(), origin.y + s.y());
      // Older parts of the trail fade out.
      const float a =
          0.25f + 0.75f * static_cast<float>(f - first + 1) / static_cast<float>(last - first + 1);
      if (f > first && s.z() > -1.f && s.z() < 1.f)
        draw->AddLine(previous, p, ImGui::ColorConvertFloat4ToU32(ImVec4(r, gr, b, a)), 2.f);
      previous = p;
    }
    draw->AddCircleFilled(previous, 3.f, ImGui::ColorConvertFloat4ToU32(ImVec4(r, gr, b, 1.f)));
  }
}

}  // namespace ss
