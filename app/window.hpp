#pragma once
// The studio in a GLFW window.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "panels/studio_context.hpp"

namespace ss {

struct WindowOptions {
  std::string demo = "wavy";
  std::filesystem::path project;
  std::filesystem::path capture;  // a capture folder, instead of a project or the demo
  bool empty_scene = false;       // start with nothing (files to import, no scene named)
  std::vector<std::filesystem::path> imports;  // imported into the opened scene, as detected
  std::optional<Workspace> workspace;
  int width = 0, height = 0;  // 0: from settings
  std::filesystem::path
      screenshot;  // write the window's pixels here after `frames` frames, then quit
  int frames = 3;
  bool isolated = false;  // no settings, no autosave (screenshots, tests)
};

// Exit code when no display could be opened; the caller falls back to the headless demo.
constexpr int kNoDisplay = 3;

// Files dropped on the window (GLFW's drop callback): previewed in the import dialog exactly as
// File > Import does.
void drop_files(StudioCommands& commands, int count, const char** paths);

// Runs the window until the user quits. Returns 0, kNoDisplay, or 1 on error (message on stderr).
int run_window(const WindowOptions& options);

}  // namespace ss
