#include "app/window.hpp"

#include <GLFW/glfw3.h>
#include <imgui_impl_glfw.h>

#include <cfloat>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iostream>

#include "app/gui_frame.hpp"
#include "app/resources.hpp"
#include "app/settings.hpp"
#include "app/studio.hpp"
#include "core/io/autosave_store.hpp"
#include "render/gl/proc_lookup.hpp"
#include "render/gui_backend.hpp"

namespace ss {

namespace {

void* glfw_lookup(const char* name) {
  return reinterpret_cast<void*>(glfwGetProcAddress(name));
}

std::string g_glfw_error;
void on_glfw_error(int, const char* description) {
  g_glfw_error = description ? description : "";
}

KeyBindings glfw_keys() {
  // One GLFW key per Key, in the enum's order.
  static constexpr int kGlfw[kKeyCount] = {
      GLFW_KEY_F,      GLFW_KEY_F1,   GLFW_KEY_N,    GLFW_KEY_O,    GLFW_KEY_S,
      GLFW_KEY_Q,      GLFW_KEY_B,    GLFW_KEY_D,    GLFW_KEY_G,    GLFW_KEY_M,
      GLFW_KEY_R,      GLFW_KEY_W,    GLFW_KEY_X,    GLFW_KEY_Y,    GLFW_KEY_Z,
      GLFW_KEY_DELETE, GLFW_KEY_HOME, GLFW_KEY_KP_1, GLFW_KEY_KP_3, GLFW_KEY_KP_7,
      GLFW_KEY_1,      GLFW_KEY_2,    GLFW_KEY_3,    GLFW_KEY_4,    GLFW_KEY_5};
  KeyBindings k;
  for (int i = 0; i < kKeyCount; ++i) k.native[static_cast<std::size_t>(i)] = kGlfw[i];
  return k;
}

bool user_input_this_frame(const ImGuiIO& io) {
  if (io.MouseDelta.x != 0.f || io.MouseDelta.y != 0.f || io.MouseWheel != 0.f) return true;
  for (bool down : io.MouseDown)
    if (down) return true;
  for (bool down : io.KeysDown)
    if (down) return true;
  return !io.InputQueueCharacters.empty();
}

// The studio the drop callback hands files to (one window per process).
StudioCommands* g_drop_target = nullptr;

void on_glfw_drop(GLFWwindow*, int count, const char** paths) {
  if (g_drop_target) drop_files(*g_drop_target, count, paths);
}

}  // namespace

void drop_files(StudioCommands& commands, int count, const char** paths) {
  std::vector<std::filesystem::path> files;
  for (int i = 0; i < count; ++i)
    if (paths[i]) files.emplace_back(paths[i]);
  if (!files.empty()) commands.request_import(std::move(files));
}

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// An OpenGL 3.3 core window of `width` x `height` with its context current, or nullptr (said on
// stderr).
GLFWwindow* open_window(const WindowOptions& options, int width, int height) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_RESIZABLE, options.screenshot.empty() ? GLFW_TRUE : GLFW_FALSE);
  GLFWwindow* window = glfwCreateWindow(width, height, "Strand Studio", nullptr, nullptr);
  if (!window) {
    std::cerr << "strand-studio: cannot create an OpenGL 3.3 window (" << g_glfw_error << ")\n";
    return nullptr;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.screenshot.empty() ? 1 : 0);
  return window;
}

// With files to import the scene opens at once (an import job finishing before a scene job would
// be replaced by it), then each file is imported as a job with what was detected in it.
void start_scene_then_import(Studio& studio, const WindowOptions& options) {
  std::string error;
  bool opened = true;
  if (!options.capture.empty())
    opened = studio.open_capture_now(options.capture, &error);
  else if (!options.project.empty())
    opened = studio.open_project_now(options.project, &error);
  else if (!options.empty_scene)
    studio.load_demo_now(options.demo);
  if (!opened) studio.post(Message::Error, error);
  for (const std::filesystem::path& file : options.imports) studio.import_file(file, {});
}

// The scene loads as a job so the first frame appears at once, with progress in the status
// bar; a screenshot waits for it.
void start_scene(Studio& studio, const WindowOptions& options) {
  if (!options.imports.empty()) {
    start_scene_then_import(studio, options);
  } else if (!options.capture.empty()) {
    studio.open_capture(options.capture);
  } else if (!options.project.empty()) {
    studio.open_project(options.project);
  } else {
    studio.load_demo(options.demo);
  }
  if (options.workspace) studio.set_workspace(*options.workspace);
}

// Draws one frame of the studio into the window's framebuffer; returns whether input arrived.
bool draw_frame(GLFWwindow* window, Studio& studio, const WindowOptions& options, int* fb_width,
                int* fb_height) {
  gui_backend_new_frame();
  ImGui_ImplGlfw_NewFrame();
  ImGuiIO& io = ImGui::GetIO();
  if (!options.screenshot.empty()) {
    // A screenshot shows the studio as the snapshot command does: no pointer over it.
    io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    io.DeltaTime = 1.f / 60.f;
  }
  const bool active = user_input_this_frame(io);
  ImGui::NewFrame();
  studio.build_ui();
  ImGui::Render();
  glfwGetFramebufferSize(window, fb_width, fb_height);
  gui_backend_render(ImGui::GetDrawData(), *fb_width, *fb_height);
  return active;
}

// SIGTERM, SIGHUP and SIGINT end the studio through its quit path (lock released, unsaved work
// autosaved for the next start) instead of killing it. The handler only records the signal; the
// frame loop, which wakes at least every 0.25 s, acts on it. A second signal kills as usual
// (SA_RESETHAND), should the quit path itself hang.
volatile std::sig_atomic_t g_stop_signal = 0;

void on_stop_signal(int signal) {
  g_stop_signal = signal;
}

void install_stop_signals() {
  struct sigaction action = {};
  action.sa_handler = on_stop_signal;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGTERM, SIGHUP, SIGINT}) sigaction(signal, &action, nullptr);
}

const char* stop_signal_name(int signal) {
  switch (signal) {
    case SIGTERM:
      return "SIGTERM";
    case SIGHUP:
      return "SIGHUP";
    default:
      return "SIGINT";
  }
}

// Frames until the studio quits (or, with a screenshot, until the scene has settled for
// options.frames frames and the picture is written).
void run_frames(GLFWwindow* window, Studio& studio, const WindowOptions& options,
                std::chrono::steady_clock::time_point start) {
  int settled_frames = 0;
  bool reported_ready = false;
  for (int frame = 0; !studio.quit_requested(); ++frame) {
    // Redraw on input, while jobs run or the camera moves; otherwise sleep until an event.
    if (frame < 5 || studio.wants_continuous_frames() || !options.screenshot.empty())
      glfwPollEvents();
    else
      glfwWaitEventsTimeout(0.25);
    if (glfwWindowShouldClose(window)) {
      glfwSetWindowShouldClose(window, GLFW_FALSE);
      studio.request_quit();
    }
    if (const int signal = g_stop_signal) {
      std::cerr << "strand-studio: " << studio.quit_on_signal(stop_signal_name(signal)) << "\n";
      break;
    }
    int fb_width = 0, fb_height = 0;
    const bool active = draw_frame(window, studio, options, &fb_width, &fb_height);
    if (frame == 0) std::cerr << "strand-studio: first frame after " << ms_since(start) << " ms\n";
    const bool loading = studio.loading() || (!options.imports.empty() && !studio.jobs().idle());
    if (!loading && !reported_ready) {
      reported_ready = true;
      std::cerr << "strand-studio: scene ready after " << ms_since(start) << " ms\n";
    }
    settled_frames = loading ? 0 : settled_frames + 1;
    if (!options.screenshot.empty() && settled_frames >= options.frames) {
      write_png(options.screenshot, read_default_framebuffer(fb_width, fb_height));
      std::cout << "wrote " << options.screenshot.string() << "\n";
      break;
    }
    glfwSwapBuffers(window);
    studio.tick(glfwGetTime(), active);
  }
}

}  // namespace

int run_window(const WindowOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  glfwSetErrorCallback(on_glfw_error);
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland)) return kNoDisplay;
  if (!glfwInit()) {
    std::cerr << "strand-studio: cannot open the display (" << g_glfw_error << ")\n";
    return kNoDisplay;
  }
  const std::filesystem::path config_dir =
      options.isolated ? std::filesystem::path() : default_config_dir();
  std::string warning;
  const StudioSettings settings = load_settings(config_dir, &warning);
  const int width = options.width > 0 ? options.width : settings.window_width;
  const int height = options.height > 0 ? options.height : settings.window_height;
  GLFWwindow* window = open_window(options, width, height);
  if (!window) {
    glfwTerminate();
    return kNoDisplay;
  }
  int code = 0;
  try {
    if (const char* missing = gl::load_gl(&glfw_lookup))
      throw std::runtime_error(std::string("the OpenGL driver lacks ") + missing);
    ImGuiContext* gui = create_gui_context();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    if (!gui_backend_init()) throw std::runtime_error("the ImGui OpenGL3 backend failed to start");
    {
      auto engine = create_gl_engine(resource_dir() / "shaders");
      StudioOptions studio_options;
      studio_options.config_dir = config_dir;
      if (!options.isolated) studio_options.autosave_dir = AutosaveStore::default_dir();
      studio_options.worker_threads = 2;
      Studio studio(*engine, studio_options);
      studio.set_key_bindings(glfw_keys());
      g_drop_target = &studio;
      glfwSetDropCallback(window, on_glfw_drop);
      if (!warning.empty()) studio.post(Message::Warning, warning);
      start_scene(studio, options);
      install_stop_signals();
      run_frames(window, studio, options, start);
      glfwSetDropCallback(window, nullptr);
      g_drop_target = nullptr;
      int w = width, h = height;
      glfwGetWindowSize(window, &w, &h);
      studio.shutdown(w, h);
    }
    gui_backend_shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext(gui);
  } catch (const std::exception& e) {
    std::cerr << "strand-studio: " << e.what() << "\n";
    code = 1;
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  return code;
}

}  // namespace ss
