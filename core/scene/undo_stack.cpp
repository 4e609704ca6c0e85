#include "core/scene/undo_stack.hpp"

#include <algorithm>

namespace ss {

namespace {
// Same user-visible state; the revision is ignored because every restore refreshes it.
bool same_state(const std::optional<Node>& a, const std::optional<Node>& b) {
  if (!a || !b) return !a && !b;
  return a->kind == b->kind && a->name == b->name && a->parent == b->parent &&
         a->local == b->local && a->visible == b->visible && a->selected == b->selected &&
         a->payload == b->payload;
}

// Clears a flag on scope exit, so a throwing restore cannot leave the stack deaf to edits.
struct FlagGuard {
  bool& flag;
  explicit FlagGuard(bool& f) : flag(f) { flag = true; }
  ~FlagGuard() { flag = false; }
};
}  // namespace

UndoStack::UndoStack(Scene& scene) : scene_(scene) {
  scene_.set_observer(this);
}

UndoStack::~UndoStack() {
  scene_.set_observer(nullptr);
}

void UndoStack::begin(std::string label, std::string merge_key) {
  if (open_) commit();
  open_.emplace();
  open_->label = std::move(label);
  open_->merge_key = std::move(merge_key);
  implicit_ = false;
}

void UndoStack::before_change(NodeId id) {
  if (replaying_) return;
  if (!open_) {
    open_.emplace();
    open_->label = "Edit";
    implicit_ = true;
  }
  if (open_->before.count(id)) return;
  // The first announcement comes before anything in the step has changed.
  if (open_->touched.empty()) open_->order_before = scene_.order();
  const Node* node = scene_.find(id);
  open_->before[id] = node ? std::optional<Node>(*node) : std::nullopt;
  open_->touched.push_back(id);
}

void UndoStack::after_change() {
  if (replaying_ || !implicit_ || !open_) return;
  implicit_ = false;
  commit();
}

void UndoStack::finish(Step& step) {
  const bool touched_any = !step.touched.empty();
  for (NodeId id : step.touched) {
    const Node* node = scene_.find(id);
    step.after[id] = node ? std::optional<Node>(*node) : std::nullopt;
  }
  // Drop nodes whose state did not change, e.g. a drag released in place.
  std::vector<NodeId> kept;
  for (NodeId id : step.touched)
    if (same_state(step.before[id], step.after[id])) {
      step.before.erase(id);
      step.after.erase(id);
    } else {
      kept.push_back(id);
    }
  step.touched = std::move(kept);
  if (touched_any && scene_.order() != step.order_before) {
    step.reordered = true;
    step.order_after = scene_.order();
  } else {
    step.reordered = false;
    step.order_before.clear();
    step.order_after.clear();
  }
}

void UndoStack::commit() {
  if (!open_) return;
  Step step = std::move(*open_);
  open_.reset();
  implicit_ = false;
  finish(step);
  if (step.touched.empty() && !step.reordered) return;
  steps_.resize(cursor_);  // a new edit discards the redo branch
  if (saved_valid_ && saved_cursor_ > cursor_) saved_valid_ = false;
  Step* top = steps_.empty() ? nullptr : &steps_.back();
  if (merge_allowed_ && top && !step.merge_key.empty() && top->merge_key == step.merge_key &&
      !(saved_valid_ && saved_cursor_ == cursor_)) {
    for (NodeId id : step.touched) {
      if (!top->before.count(id)) {
        top->before[id] = step.before[id];
        top->touched.push_back(id);
      }
      top->after[id] = step.after[id];
    }
    std::vector<NodeId> kept;
    for (NodeId id : top->touched)
      if (same_state(top->before[id], top->after[id])) {
        top->before.erase(id);
        top->after.erase(id);
      } else {
        kept.push_back(id);
      }
    top->touched = std::move(kept);
    if (step.reordered) {
      // Without a reorder of its own, top's order before equals the order this step started at.
      if (!top->reordered) top->order_before = std::move(step.order_before);
      top->order_after = std::move(step.order_after);
      top->reordered = top->order_before != top->order_after;
      if (!top->reordered) {
        top->order_before.clear();
        top->order_after.clear();
      }
    }
    if (top->touched.empty() && !top->reordered) {
      // The merged edits cancel out (a drag released where it started): nothing left to undo.
      steps_.pop_back();
      cursor_ = steps_.size();
      merge_allowed_ = false;
    }
    return;
  }
  steps_.push_back(std::move(step));
  cursor_ = steps_.size();
  merge_allowed_ = true;
}

void UndoStack::cancel() {
  if (!open_) return;
  Step step = std::move(*open_);
  open_.reset();
  implicit_ = false;
  if (step.touched.empty()) return;
  // order_before was taken at the first touch; restoring it undoes any reordering too.
  step.reordered = true;
  apply(step, false);
}

void UndoStack::apply(const Step& step, bool forward) {
  FlagGuard guard(replaying_);
  const auto& states = forward ? step.after : step.before;
  // Removals go children-first (reverse of the parents-first touch order), the rest in touch
  // order; Scene::restore keeps parents first meanwhile and the recorded order is put back last.
  std::vector<NodeId> removals, others;
  for (NodeId id : step.touched) (states.at(id) ? others : removals).push_back(id);
  for (auto it = removals.rbegin(); it != removals.rend(); ++it) scene_.restore(*it, std::nullopt);
  for (NodeId id : others) scene_.restore(id, states.at(id));
  if (step.reordered) scene_.reorder(forward ? step.order_after : step.order_before);
}

bool UndoStack::undo() {
  if (open_) commit();
  if (!can_undo()) return false;
  --cursor_;
  apply(steps_[cursor_], false);
  merge_allowed_ = false;
  return true;
}

bool UndoStack::redo() {
  if (open_) commit();
  if (!can_redo()) return false;
  apply(steps_[cursor_], true);
  ++cursor_;
  merge_allowed_ = false;
  return true;
}

std::string UndoStack::undo_label() const {
  return can_undo() ? steps_[cursor_ - 1].label : "";
}
std::string UndoStack::redo_label() const {
  return can_redo() ? steps_[cursor_].label : "";
}

void UndoStack::clear() {
  steps_.clear();
  cursor_ = 0;
  open_.reset();
  implicit_ = false;
  merge_allowed_ = false;
  saved_cursor_ = 0;
  saved_valid_ = true;
}

}  // namespace ss
