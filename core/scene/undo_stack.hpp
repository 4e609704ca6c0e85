#pragma once
// Undo/redo of scene edits. A step stores, for every node it touched, the state before and after.
// `begin(label, merge_key)` opens a step; every scene mutation until `commit()` joins it. A step
// committed with the same non-empty merge key as the step on top (and nothing undone since) is
// merged into it, so a continuous drag or repeated nudges become one undo step. Mutations made
// while no step is open become one step each.
#include "core/scene/scene.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ss {

class UndoStack : public SceneObserver {
 public:
  explicit UndoStack(Scene& scene);
  ~UndoStack() override;
  UndoStack(const UndoStack&) = delete;
  UndoStack& operator=(const UndoStack&) = delete;

  void begin(std::string label, std::string merge_key = {});
  // Closes the open step; a step that changed nothing is dropped.
  void commit();
  // Closes the open step and reverts what it changed.
  void cancel();
  bool in_step() const { return open_.has_value(); }

  bool can_undo() const { return cursor_ > 0; }
  bool can_redo() const { return cursor_ < steps_.size(); }
  bool undo();
  bool redo();
  // Runs `edit` without recording it: for data derived from recorded edits (fibres regrown from
  // guides), which undo and redo bring back by deriving it again.
  template <class Edit>
  void untracked(Edit&& edit) {
    const bool was = replaying_;
    replaying_ = true;
    try {
      edit();
    } catch (...) {
      replaying_ = was;
      throw;
    }
    replaying_ = was;
  }
  std::string undo_label() const;
  std::string redo_label() const;
  std::size_t size() const { return steps_.size(); }

  // Forgets all steps (after loading a project) and marks the scene clean.
  void clear();
  // Clean/dirty relative to the last save.
  void mark_saved() {
    saved_cursor_ = cursor_;
    saved_valid_ = true;
  }
  // The scene holds work no file has (restored autosave): dirty until the next save.
  void mark_unsaved() { saved_valid_ = false; }
  bool dirty() const { return !saved_valid_ || saved_cursor_ != cursor_; }

  void before_change(NodeId id) override;
  void after_change() override;

 private:
  struct Step {
    std::string label, merge_key;
    std::vector<NodeId> touched;  // in first-touch order
    std::map<NodeId, std::optional<Node>> before, after;
    // Scene order around the step, kept only when the step changed it (add, remove, reparent),
    // so undo puts nodes back exactly where they were in the outliner.
    bool reordered = false;
    std::vector<NodeId> order_before, order_after;
  };
  void finish(Step& step);
  void apply(const Step& step, bool forward);

  Scene& scene_;
  std::vector<Step> steps_;
  std::size_t cursor_ = 0;  // steps_[0, cursor_) are done
  std::optional<Step> open_;
  bool implicit_ = false;  // the open step was started by a lone mutation
  bool replaying_ = false;
  bool merge_allowed_ = false;
  std::size_t saved_cursor_ = 0;
  bool saved_valid_ = true;
};

}  // namespace ss
