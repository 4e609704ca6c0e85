#pragma once
// What a workspace module may use of the studio: the scene and its undo stack, the job runner,
// the engine, the viewport and file dialog, messages, and the switch between workspaces.
#include <filesystem>

#include "core/jobs/job_runner.hpp"
#include "core/scene/scene.hpp"
#include "core/scene/undo_stack.hpp"
#include "panels/studio_context.hpp"
#include "panels/workspace_module.hpp"
#include "render/engine.hpp"

namespace ss {

class WorkspaceHost : public MessageSink {
 public:
  virtual Scene& scene() = 0;
  virtual UndoStack& undo() = 0;
  virtual JobRunner& jobs() = 0;
  virtual RenderEngine& engine() = 0;
  virtual ViewportState& viewport() = 0;
  virtual FileDialogState& file_dialog() = 0;
  virtual Workspace workspace() const = 0;
  virtual void set_workspace(Workspace w) = 0;
  virtual void frame_all() = 0;
  // Replaces the scene with a capture folder, as a job (the Capture module hears of it through
  // on_capture_opened).
  virtual void open_capture(const std::filesystem::path& folder) = 0;
  // The module of workspace `w`.
  virtual WorkspaceModule& module(Workspace w) = 0;

  template <class T>
  T& module_of() {
    return dynamic_cast<T&>(module(T::kInfo.id));
  }
};

// A consistent copy of the scene for a job on another thread: payloads are shared, immutable.
std::shared_ptr<Scene> snapshot_of(const Scene& scene);

}  // namespace ss
