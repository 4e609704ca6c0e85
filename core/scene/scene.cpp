#include "core/scene/scene.hpp"

#include <algorithm>
#include <atomic>
#include <unordered_set>

namespace ss {

namespace {
// Revisions are unique across the whole process so a (node, revision) pair never repeats, even
// after undo restores an older payload or a project is reloaded.
std::uint64_t next_revision() {
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}
}  // namespace

NodeId Scene::add(std::string name, Payload payload, NodeId parent, Transform local) {
  if (parent != 0 && !contains(parent)) parent = 0;
  const NodeId id = next_id_++;
  notify(id);
  Node node;
  node.id = id;
  node.kind = payload_kind(payload);
  node.name = std::move(name);
  node.parent = parent;
  node.local = local;
  node.payload = std::move(payload);
  node.revision = next_revision();
  nodes_.emplace(id, std::move(node));
  order_.push_back(id);
  ++version_;
  notify_done();
  return id;
}

void Scene::remove(NodeId id) {
  if (!contains(id)) return;
  // Collect the subtree; order_ lists parents before children, so one pass suffices. `doomed`
  // stays parents-first, which is the order the observer records (and undo re-creates) them in.
  std::vector<NodeId> doomed{id};
  std::unordered_set<NodeId> in_subtree{id};
  for (NodeId n : order_)
    if (!in_subtree.count(n) && in_subtree.count(nodes_.at(n).parent)) {
      doomed.push_back(n);
      in_subtree.insert(n);
    }
  for (NodeId n : doomed) notify(n);
  for (NodeId n : doomed) nodes_.erase(n);
  order_.erase(std::remove_if(order_.begin(), order_.end(),
                              [&](NodeId n) { return in_subtree.count(n) != 0; }),
               order_.end());
  ++version_;
  notify_done();
}

const Node* Scene::find(NodeId id) const {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

Node* Scene::find_mutable(NodeId id) {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

std::vector<NodeId> Scene::children(NodeId parent) const {
  std::vector<NodeId> out;
  for (NodeId n : order_)
    if (nodes_.at(n).parent == parent) out.push_back(n);
  return out;
}

std::vector<NodeId> Scene::nodes_of_kind(NodeKind kind) const {
  std::vector<NodeId> out;
  for (NodeId n : order_)
    if (nodes_.at(n).kind == kind) out.push_back(n);
  return out;
}

const Node* Scene::first_of_kind(NodeKind kind) const {
  for (NodeId n : order_)
    if (nodes_.at(n).kind == kind) return &nodes_.at(n);
  return nullptr;
}

void Scene::touch(Node& node) {
  node.revision = next_revision();
  ++version_;
}

void Scene::set_name(NodeId id, std::string name) {
  Node* node = find_mutable(id);
  if (!node || node->name == name) return;
  notify(id);
  node->name = std::move(name);
  touch(*node);
  notify_done();
}

void Scene::set_transform(NodeId id, const Transform& local) {
  Node* node = find_mutable(id);
  if (!node || node->local == local) return;
  notify(id);
  node->local = local;
  touch(*node);
  notify_done();
}

void Scene::set_visible(NodeId id, bool visible) {
  Node* node = find_mutable(id);
  if (!node || node->visible == visible) return;
  notify(id);
  node->visible = visible;
  touch(*node);
  notify_done();
}

void Scene::set_payload(NodeId id, Payload payload) {
  Node* node = find_mutable(id);
  // Payloads compare by pointer: installing the snapshot already held is not a change.
  if (!node || node->payload == payload) return;
  notify(id);
  node->payload = std::move(payload);
  node->kind = payload_kind(node->payload);
  touch(*node);
  notify_done();
}

bool Scene::set_parent(NodeId id, NodeId parent) {
  Node* node = find_mutable(id);
  if (!node || (parent != 0 && !contains(parent))) return false;
  // Walk up from the new parent. A restored state may point at a missing parent or (from a
  // damaged file) contain a loop, so stop at a missing node and after size() steps.
  std::size_t steps = 0;
  for (const Node* p = find(parent); p; p = p->parent ? find(p->parent) : nullptr) {
    if (p->id == id || ++steps > nodes_.size()) return false;
  }
  if (node->parent == parent) return true;
  notify(id);
  node->parent = parent;
  touch(*node);
  // Keep parents before children in order_: moves the subtree behind the new parent if needed.
  repair_order();
  notify_done();
  return true;
}

void Scene::set_selected(NodeId id, bool selected) {
  Node* node = find_mutable(id);
  if (!node || node->selected == selected) return;
  notify(id);
  node->selected = selected;
  touch(*node);
  notify_done();
}

void Scene::select_only(NodeId id) {
  // One mutation for the whole click, so the undo stack records it as one step.
  std::vector<Node*> flips;
  for (NodeId n : order_) {
    Node& node = nodes_.at(n);
    if (node.selected != (n == id)) flips.push_back(&node);
  }
  if (flips.empty()) return;
  for (Node* node : flips) notify(node->id);
  for (Node* node : flips) {
    node->selected = !node->selected;
    touch(*node);
  }
  notify_done();
}

std::vector<NodeId> Scene::selection() const {
  std::vector<NodeId> out;
  for (NodeId n : order_)
    if (nodes_.at(n).selected) out.push_back(n);
  return out;
}

Eigen::Matrix4f Scene::world_matrix(NodeId id) const {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  // Bounded by size() so a parent loop from a damaged file cannot hang the renderer.
  std::size_t steps = 0;
  for (const Node* node = find(id); node && steps++ < nodes_.size();
       node = node->parent ? find(node->parent) : nullptr)
    m = node->local.matrix() * m;
  return m;
}

void Scene::restore(NodeId id, const std::optional<Node>& state) {
  // 0 means "the root" in every parent field; a node with that id would make remove(0) take
  // every top-level node with it.
  if (id == 0) return;
  notify(id);
  if (!state) {
    nodes_.erase(id);
    order_.erase(std::remove(order_.begin(), order_.end(), id), order_.end());
  } else {
    Node node = *state;
    node.id = id;
    node.revision = next_revision();
    auto it = nodes_.find(id);
    const bool existed = it != nodes_.end();
    const bool reparented = existed && it->second.parent != node.parent;
    nodes_[id] = std::move(node);
    if (!existed) order_.push_back(id);
    next_id_ = std::max(next_id_, id + 1);
    // A new node may already have children (restored first), and a reparented one may now sit
    // before its parent; either breaks parents-first until repaired.
    bool out_of_place = false;
    if (!existed)
      for (const auto& [other, n] : nodes_) out_of_place |= n.parent == id && other != id;
    if (reparented) {
      const NodeId parent = nodes_.at(id).parent;
      for (NodeId n : order_) {
        if (n == id) {
          out_of_place = out_of_place || (parent != 0 && nodes_.count(parent));
          break;
        }
        if (n == parent) break;
      }
    }
    if (out_of_place) repair_order();
  }
  ++version_;
  notify_done();
}

void Scene::repair_order() {
  std::vector<NodeId> out;
  out.reserve(order_.size());
  std::unordered_set<NodeId> placed;
  std::unordered_map<NodeId, std::vector<NodeId>> waiting;  // parent -> children seen before it
  // Emits `n`, then (depth first) every node that was waiting for it.
  auto emit = [&](NodeId n) {
    std::vector<NodeId> stack{n};
    while (!stack.empty()) {
      const NodeId m = stack.back();
      stack.pop_back();
      if (!placed.insert(m).second) continue;
      out.push_back(m);
      auto it = waiting.find(m);
      if (it == waiting.end()) continue;
      const std::vector<NodeId> kids = std::move(it->second);
      waiting.erase(it);
      stack.insert(stack.end(), kids.rbegin(), kids.rend());
    }
  };
  for (NodeId n : order_) {
    const NodeId p = nodes_.at(n).parent;
    if (p == 0 || p == n || !nodes_.count(p) || placed.count(p))
      emit(n);
    else
      waiting[p].push_back(n);
  }
  // Whatever still waits hangs off a parent loop (only a damaged state can make one): keep it.
  for (NodeId n : order_)
    if (!placed.count(n)) emit(n);
  order_ = std::move(out);
}

bool Scene::reorder(const std::vector<NodeId>& order) {
  if (order.size() != nodes_.size()) return false;
  std::unordered_set<NodeId> seen;
  for (NodeId n : order) {
    auto it = nodes_.find(n);
    if (it == nodes_.end() || !seen.insert(n).second) return false;
    const NodeId p = it->second.parent;
    if (p != 0 && p != n && nodes_.count(p) && !seen.count(p)) return false;
  }
  if (order != order_) {
    order_ = order;
    ++version_;
  }
  return true;
}

void Scene::clear() {
  nodes_.clear();
  order_.clear();
  ++version_;
}

}  // namespace ss
