#pragma once
// The scene graph: nodes by stable id in insertion order. Every mutation goes through this class,
// bumps the node's revision and is reported to the observer (the undo stack records through it).
#include "core/scene/node.hpp"

#include <algorithm>
#include <functional>
#include <optional>
#include <unordered_map>
#include <vector>

namespace ss {

class SceneObserver {
 public:
  virtual ~SceneObserver() = default;
  // Called before node `id` changes, is added (it does not exist yet) or is removed.
  virtual void before_change(NodeId id) = 0;
  // Called once the mutation that announced itself through before_change is complete.
  virtual void after_change() = 0;
};

class Scene {
 public:
  // Adds a node; its kind follows the payload. Returns the new stable id (never reused).
  NodeId add(std::string name, Payload payload, NodeId parent = 0, Transform local = {});
  // Removes a node and its whole subtree.
  void remove(NodeId id);

  const Node* find(NodeId id) const;
  bool contains(NodeId id) const { return find(id) != nullptr; }
  // Node ids in insertion order (parents always precede children).
  const std::vector<NodeId>& order() const { return order_; }
  std::vector<NodeId> children(NodeId parent) const;
  std::vector<NodeId> nodes_of_kind(NodeKind kind) const;
  // First node of the kind, or nullptr.
  const Node* first_of_kind(NodeKind kind) const;
  std::size_t size() const { return nodes_.size(); }

  void set_name(NodeId id, std::string name);
  void set_transform(NodeId id, const Transform& local);
  void set_visible(NodeId id, bool visible);
  void set_payload(NodeId id, Payload payload);
  // Reparents a node; refuses (returns false) to create a cycle.
  bool set_parent(NodeId id, NodeId parent);

  // Selection: flags on the nodes, changed through the same recorded path as any edit.
  void select_only(NodeId id);  // 0 clears the selection
  void set_selected(NodeId id, bool selected);
  std::vector<NodeId> selection() const;

  // Local-to-world matrix (parents' transforms composed).
  Eigen::Matrix4f world_matrix(NodeId id) const;

  // Installs a full node state (used by undo/redo and project loading); nullopt removes `id`.
  // Keeps the node's id; the revision is bumped so caches refresh. A new node goes last in
  // order(), moved behind its parent if needed; id 0 (the root) is ignored.
  void restore(NodeId id, const std::optional<Node>& state);

  // Scene-wide change counter: increases on every mutation (dirty tracking, autosave).
  std::uint64_t version() const { return version_; }
  NodeId next_id() const { return next_id_; }
  void set_next_id(NodeId next) { next_id_ = std::max(next_id_, next); }
  void clear();

  void set_observer(SceneObserver* observer) { observer_ = observer; }

 private:
  // Undo/redo reinstates the exact outliner order of a step through reorder().
  friend class UndoStack;

  Node* find_mutable(NodeId id);
  // Moves nodes that precede their parent to just behind it (with their subtrees); nodes already
  // in a valid place keep their relative order.
  void repair_order();
  // Installs `order` if it is a parents-first permutation of the current nodes; false otherwise.
  bool reorder(const std::vector<NodeId>& order);
  void touch(Node& node);
  void notify(NodeId id) {
    if (observer_) observer_->before_change(id);
  }
  void notify_done() {
    if (observer_) observer_->after_change();
  }

  std::unordered_map<NodeId, Node> nodes_;
  std::vector<NodeId> order_;
  NodeId next_id_ = 1;
  std::uint64_t version_ = 0;
  SceneObserver* observer_ = nullptr;
};

}  // namespace ss
