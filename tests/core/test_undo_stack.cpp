// Undo/redo of scene edits: implicit and grouped steps, merging of drags, save points, cancel,
// structural edits (add/remove/reparent) restored exactly, payload sharing.
#include "core/scene/undo_stack.hpp"

#include <gtest/gtest.h>

#include <set>

namespace ss {
namespace {

Transform at(float x, float y = 0, float z = 0) {
  Transform t;
  t.translation = {x, y, z};
  return t;
}

// The user-visible state of a node, ignoring its revision.
bool same_state(const Node& a, const Node& b) {
  return a.id == b.id && a.kind == b.kind && a.name == b.name && a.parent == b.parent &&
         a.local == b.local && a.visible == b.visible && a.selected == b.selected &&
         a.payload == b.payload;
}

// A full copy of a scene's visible state: nodes in order().
std::vector<Node> snapshot(const Scene& scene) {
  std::vector<Node> out;
  for (NodeId id : scene.order()) out.push_back(*scene.find(id));
  return out;
}

::testing::AssertionResult same_scene(const std::vector<Node>& expected, const Scene& scene) {
  const std::vector<Node> got = snapshot(scene);
  if (got.size() != expected.size())
    return ::testing::AssertionFailure()
           << "scene has " << got.size() << " nodes, expected " << expected.size();
  for (std::size_t i = 0; i < got.size(); ++i)
    if (!same_state(got[i], expected[i]))
      return ::testing::AssertionFailure() << "order position " << i << ": node " << got[i].id
                                           << " '" << got[i].name << "' differs from expected node "
                                           << expected[i].id << " '" << expected[i].name << "'";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult parents_first(const Scene& scene) {
  std::set<NodeId> seen;
  if (scene.order().size() != scene.size()) return ::testing::AssertionFailure() << "size";
  for (NodeId id : scene.order()) {
    const Node* node = scene.find(id);
    if (!node || seen.count(id)) return ::testing::AssertionFailure() << "bad id " << id;
    if (node->parent != 0 && !seen.count(node->parent))
      return ::testing::AssertionFailure() << id << " precedes parent " << node->parent;
    seen.insert(id);
  }
  return ::testing::AssertionSuccess();
}

TEST(UndoStack, EachLoneMutationIsOneStep) {
  Scene scene;
  UndoStack undo(scene);
  EXPECT_FALSE(undo.can_undo());
  EXPECT_FALSE(undo.can_redo());
  EXPECT_FALSE(undo.undo());
  EXPECT_FALSE(undo.redo());

  const NodeId a = scene.add("a", std::monostate{});
  scene.set_name(a, "b");
  scene.set_transform(a, at(1));
  scene.set_visible(a, false);
  EXPECT_EQ(undo.size(), 4u);
  EXPECT_FALSE(undo.in_step());

  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(scene.find(a)->visible);
  EXPECT_EQ(scene.find(a)->local, at(1));
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->local, Transform{});
  EXPECT_EQ(scene.find(a)->name, "b");
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->name, "a");
  ASSERT_TRUE(undo.undo());
  EXPECT_FALSE(scene.contains(a));
  EXPECT_FALSE(undo.can_undo());
  EXPECT_EQ(undo.redo_label(), "Edit");

  // Redo brings back the same id.
  ASSERT_TRUE(undo.redo());
  ASSERT_TRUE(scene.contains(a));
  EXPECT_EQ(scene.find(a)->name, "a");
  while (undo.redo()) {
  }
  EXPECT_EQ(scene.find(a)->name, "b");
  EXPECT_FALSE(scene.find(a)->visible);
  EXPECT_EQ(scene.find(a)->local, at(1));
}

TEST(UndoStack, NoOpEditsRecordNothing) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  ASSERT_EQ(undo.size(), 1u);
  scene.set_name(a, "a");
  scene.set_visible(a, true);
  scene.set_transform(a, Transform{});
  EXPECT_EQ(undo.size(), 1u);

  // A grouped step whose edits cancel out is dropped, and does not cut the redo branch.
  ASSERT_TRUE(undo.undo());
  undo.begin("nothing");
  scene.set_name(a, "x");  // a does not exist right now
  undo.commit();
  EXPECT_TRUE(undo.can_redo());
  ASSERT_TRUE(undo.redo());

  undo.begin("there and back");
  scene.set_transform(a, at(5));
  scene.set_transform(a, Transform{});
  undo.commit();
  EXPECT_EQ(undo.size(), 1u);
  EXPECT_EQ(undo.undo_label(), "Edit");
}

TEST(UndoStack, BeginCommitGroupsEdits) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{});
  const std::vector<Node> start = snapshot(scene);

  undo.begin("Arrange");
  EXPECT_TRUE(undo.in_step());
  scene.set_name(a, "A");
  scene.set_transform(a, at(1));
  scene.set_transform(b, at(2));
  ASSERT_TRUE(scene.set_parent(b, a));
  const NodeId c = scene.add("c", std::monostate{}, b);
  scene.set_visible(c, false);
  undo.commit();
  EXPECT_FALSE(undo.in_step());
  EXPECT_EQ(undo.size(), 3u);
  EXPECT_EQ(undo.undo_label(), "Arrange");
  const std::vector<Node> arranged = snapshot(scene);

  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(same_scene(start, scene));
  EXPECT_EQ(undo.redo_label(), "Arrange");
  EXPECT_EQ(undo.undo_label(), "Edit");
  ASSERT_TRUE(undo.redo());
  EXPECT_TRUE(same_scene(arranged, scene));
  EXPECT_EQ(scene.find(c)->parent, b);
  EXPECT_EQ(scene.find(b)->parent, a);
}

TEST(UndoStack, BeginWhileOpenCommitsThePreviousStep) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  undo.begin("first");
  scene.set_name(a, "1");
  undo.begin("second");
  scene.set_name(a, "2");
  undo.commit();
  EXPECT_EQ(undo.size(), 3u);
  EXPECT_EQ(undo.undo_label(), "second");
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->name, "1");
  EXPECT_EQ(undo.undo_label(), "first");
}

TEST(UndoStack, UndoWhileOpenCommitsFirst) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  undo.begin("rename");
  scene.set_name(a, "z");
  ASSERT_TRUE(undo.undo());  // closes "rename" and undoes it
  EXPECT_FALSE(undo.in_step());
  EXPECT_EQ(scene.find(a)->name, "a");
  EXPECT_EQ(undo.redo_label(), "rename");
}

TEST(UndoStack, DragMergesIntoOneStep) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{});
  const Transform start = at(0.5f, 0.25f, 0);
  scene.set_transform(a, start);
  const std::size_t steps_before = undo.size();

  // 30 frames of a drag, each its own begin/commit with the same merge key.
  for (int frame = 1; frame <= 30; ++frame) {
    undo.begin("Move", "move:a");
    scene.set_transform(a, at(0.5f + 0.01f * frame, 0.25f, 0.001f * frame));
    if (frame == 10) scene.set_visible(b, false);  // a node first touched mid-drag joins too
    undo.commit();
  }
  EXPECT_EQ(undo.size(), steps_before + 1);
  EXPECT_EQ(undo.undo_label(), "Move");
  const Transform end = scene.find(a)->local;

  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->local, start);
  EXPECT_TRUE(scene.find(b)->visible);
  EXPECT_EQ(undo.size(), steps_before + 1);
  ASSERT_TRUE(undo.redo());
  EXPECT_EQ(scene.find(a)->local, end);
  EXPECT_FALSE(scene.find(b)->visible);

  // A different key, or no key, starts a new step.
  undo.begin("Move", "move:b");
  scene.set_transform(b, at(3));
  undo.commit();
  undo.begin("Nudge");
  scene.set_transform(b, at(4));
  undo.commit();
  undo.begin("Nudge");
  scene.set_transform(b, at(5));
  undo.commit();
  EXPECT_EQ(undo.size(), steps_before + 4);
}

TEST(UndoStack, NoMergeAcrossUndo) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{});
  undo.begin("Move", "move");
  scene.set_transform(a, at(1));
  undo.commit();
  scene.set_name(b, "bee");
  ASSERT_TRUE(undo.undo());  // the "Move" step is on top again
  EXPECT_EQ(undo.undo_label(), "Move");

  undo.begin("Move", "move");
  scene.set_transform(a, at(2));
  undo.commit();
  EXPECT_EQ(undo.size(), 4u);
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->local, at(1));  // not back to the origin: the steps stayed apart
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->local, Transform{});

  // Redo also breaks a merge chain.
  ASSERT_TRUE(undo.redo());
  undo.begin("Move", "move");
  scene.set_transform(a, at(3));
  undo.commit();
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(a)->local, at(1));
}

TEST(UndoStack, NoMergeAcrossSavePoint) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  undo.begin("Move", "move");
  scene.set_transform(a, at(1));
  undo.commit();
  undo.mark_saved();
  EXPECT_FALSE(undo.dirty());

  undo.begin("Move", "move");
  scene.set_transform(a, at(2));
  undo.commit();
  EXPECT_TRUE(undo.dirty());
  EXPECT_EQ(undo.size(), 3u);
  ASSERT_TRUE(undo.undo());
  EXPECT_FALSE(undo.dirty());
  EXPECT_EQ(scene.find(a)->local, at(1));  // exactly what was saved

  // Past the save point the chain merges again.
  ASSERT_TRUE(undo.redo());
  scene.set_name(a, "moved");
  undo.mark_saved();
  undo.begin("Move", "move");
  scene.set_transform(a, at(3));
  undo.commit();
  undo.begin("Move", "move");
  scene.set_transform(a, at(4));
  undo.commit();
  EXPECT_EQ(undo.size(), 5u);
  ASSERT_TRUE(undo.undo());
  EXPECT_FALSE(undo.dirty());
  EXPECT_EQ(scene.find(a)->local, at(2));
}

TEST(UndoStack, DragBackToTheStartLeavesNoStep) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  undo.mark_saved();
  for (int frame = 1; frame <= 5; ++frame) {
    undo.begin("Move", "move");
    scene.set_transform(a, at(frame < 5 ? 0.1f * frame : 0.0f));
    undo.commit();
  }
  EXPECT_EQ(scene.find(a)->local, Transform{});
  EXPECT_EQ(undo.size(), 1u);
  EXPECT_FALSE(undo.dirty());
  EXPECT_EQ(undo.undo_label(), "Edit");
}

TEST(UndoStack, CancelReverts) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId other = scene.add("other", std::monostate{});
  const std::vector<Node> start = snapshot(scene);
  const std::size_t steps = undo.size();

  undo.begin("Tweak");
  scene.set_name(a, "A");
  scene.set_transform(b, at(2));
  const NodeId c = scene.add("c", std::monostate{}, b);
  ASSERT_TRUE(scene.set_parent(a, other));
  scene.remove(b);
  undo.cancel();
  EXPECT_FALSE(undo.in_step());
  EXPECT_FALSE(scene.contains(c));
  EXPECT_TRUE(same_scene(start, scene));
  EXPECT_TRUE(parents_first(scene));
  EXPECT_EQ(undo.size(), steps);

  // Cancel does not cut the redo branch.
  ASSERT_TRUE(undo.undo());
  undo.begin("Tweak");
  scene.set_name(a, "again");
  undo.cancel();
  EXPECT_TRUE(undo.can_redo());
  undo.cancel();  // nothing open: harmless
}

TEST(UndoStack, CancelOfSubtreeRemovalKeepsParentsFirst) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId first = scene.add("first", std::monostate{});
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId c = scene.add("c", std::monostate{}, b);
  const NodeId last = scene.add("last", std::monostate{});
  const std::vector<Node> start = snapshot(scene);
  undo.begin("Delete");
  scene.remove(a);
  undo.cancel();
  EXPECT_TRUE(parents_first(scene));
  EXPECT_TRUE(same_scene(start, scene));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{first, a, b, c, last}));
}

TEST(UndoStack, RemoveSubtreeAndUndoRestoresEveryNode) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId head = scene.add("head", std::make_shared<const MeshData>());
  const NodeId hair = scene.add("hair", std::monostate{});
  const NodeId guides = scene.add("guides", std::make_shared<const GuideSetData>(), hair);
  const NodeId fibres = scene.add("fibres", std::make_shared<const StrandSetData>(), hair);
  const NodeId clump = scene.add("clump", std::monostate{}, guides);
  const NodeId rig = scene.add("rig", std::make_shared<const CameraRigData>());
  scene.set_transform(guides, at(0, 0.1f));
  scene.select_only(fibres);
  const std::vector<Node> start = snapshot(scene);
  const std::uint64_t fibres_rev = scene.find(fibres)->revision;

  scene.remove(hair);
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{head, rig}));
  EXPECT_TRUE(scene.selection().empty());

  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(parents_first(scene));
  // Every node back, with its id, state and place in the outliner.
  EXPECT_TRUE(same_scene(start, scene));
  EXPECT_EQ(scene.selection(), std::vector<NodeId>{fibres});
  EXPECT_EQ(scene.find(clump)->parent, guides);
  // Restored nodes carry fresh revisions so the renderer re-uploads them.
  EXPECT_GT(scene.find(fibres)->revision, fibres_rev);

  ASSERT_TRUE(undo.redo());
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{head, rig}));
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(same_scene(start, scene));
}

TEST(UndoStack, ReparentUndoRestoresOrder) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId a1 = scene.add("a1", std::monostate{}, a);
  const NodeId b = scene.add("b", std::monostate{});
  const NodeId c = scene.add("c", std::monostate{});
  const std::vector<Node> start = snapshot(scene);
  ASSERT_TRUE(scene.set_parent(a, c));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{b, c, a, a1}));
  const std::vector<Node> moved = snapshot(scene);
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(same_scene(start, scene));
  ASSERT_TRUE(undo.redo());
  EXPECT_TRUE(same_scene(moved, scene));
}

TEST(UndoStack, RedoOfAddThenReparentKeepsParentsFirst) {
  // One step that creates a node and moves an older node under it: redo re-creates the new
  // node last, and the older node must still end up behind it.
  Scene scene;
  UndoStack undo(scene);
  const NodeId old = scene.add("old", std::monostate{});
  const NodeId keep = scene.add("keep", std::monostate{});
  undo.begin("Group");
  const NodeId group = scene.add("group", std::monostate{});
  ASSERT_TRUE(scene.set_parent(old, group));
  undo.commit();
  const std::vector<Node> grouped = snapshot(scene);
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{keep, group, old}));
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{old, keep}));
  ASSERT_TRUE(undo.redo());
  EXPECT_TRUE(parents_first(scene));
  EXPECT_TRUE(same_scene(grouped, scene));
}

TEST(UndoStack, UndoRestoresTheSamePayloadPointer) {
  Scene scene;
  UndoStack undo(scene);
  auto original = std::make_shared<const StrandSetData>(StrandSetData::uniform(4, 3));
  const NodeId s = scene.add("strands", original);
  auto edited = std::make_shared<StrandSetData>(*original);
  edited->positions.array() += 1.0f;
  std::shared_ptr<const StrandSetData> edited_c = edited;
  scene.set_payload(s, edited_c);

  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(s)->as<StrandSetData>().get(), original.get());
  ASSERT_TRUE(undo.redo());
  EXPECT_EQ(scene.find(s)->as<StrandSetData>().get(), edited_c.get());

  // Removal and its undo bring back the very same snapshot as well.
  scene.remove(s);
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.find(s)->as<StrandSetData>().get(), edited_c.get());
  // The undo history keeps the old snapshot alive without copying it.
  EXPECT_GE(original.use_count(), 2);
}

TEST(UndoStack, NewEditDropsRedoBranch) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  scene.set_name(a, "1");
  scene.set_name(a, "2");
  ASSERT_TRUE(undo.undo());
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(undo.can_redo());
  EXPECT_EQ(undo.size(), 3u);
  scene.set_visible(a, false);
  EXPECT_FALSE(undo.can_redo());
  EXPECT_EQ(undo.size(), 2u);
  EXPECT_FALSE(undo.redo());
  EXPECT_EQ(scene.find(a)->name, "a");
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(scene.find(a)->visible);
  EXPECT_EQ(scene.find(a)->name, "a");
}

TEST(UndoStack, DirtyTracksTheSavePoint) {
  Scene scene;
  UndoStack undo(scene);
  EXPECT_FALSE(undo.dirty());
  const NodeId a = scene.add("a", std::monostate{});
  EXPECT_TRUE(undo.dirty());
  undo.mark_saved();
  EXPECT_FALSE(undo.dirty());

  scene.set_name(a, "b");
  EXPECT_TRUE(undo.dirty());
  ASSERT_TRUE(undo.undo());
  EXPECT_FALSE(undo.dirty());  // back at the save point
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(undo.dirty());  // before the save point is dirty too
  ASSERT_TRUE(undo.redo());
  EXPECT_FALSE(undo.dirty());

  // A no-op edit keeps the scene clean.
  scene.set_name(a, "a");
  EXPECT_FALSE(undo.dirty());

  // Once the saved state is on a dropped redo branch it cannot be reached again.
  scene.set_name(a, "c");
  undo.mark_saved();
  ASSERT_TRUE(undo.undo());
  scene.set_name(a, "d");
  EXPECT_TRUE(undo.dirty());
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(undo.dirty());
  while (undo.undo()) EXPECT_TRUE(undo.dirty());

  // clear() forgets the history and calls the current scene clean.
  undo.clear();
  EXPECT_FALSE(undo.dirty());
  EXPECT_FALSE(undo.can_undo());
  EXPECT_FALSE(undo.can_redo());
  EXPECT_EQ(undo.size(), 0u);
}

TEST(UndoStack, MarkUnsavedStaysDirtyUntilSaved) {
  // A restored autosave is work no file holds: no amount of undo makes it clean.
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  undo.clear();
  undo.mark_unsaved();
  EXPECT_TRUE(undo.dirty());
  scene.set_name(a, "b");
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(undo.dirty());
  ASSERT_TRUE(undo.redo());
  undo.mark_saved();
  EXPECT_FALSE(undo.dirty());
  ASSERT_TRUE(undo.undo());
  EXPECT_TRUE(undo.dirty());
}

TEST(UndoStack, SelectionChangesAreUndoable) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{});
  const NodeId c = scene.add("c", std::monostate{});
  scene.set_selected(a, true);
  scene.set_selected(c, true);
  const std::size_t steps = undo.size();

  scene.select_only(b);  // one click, one step, however many flags flip
  EXPECT_EQ(undo.size(), steps + 1);
  EXPECT_EQ(scene.selection(), std::vector<NodeId>{b});
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.selection(), (std::vector<NodeId>{a, c}));
  ASSERT_TRUE(undo.redo());
  EXPECT_EQ(scene.selection(), std::vector<NodeId>{b});

  scene.select_only(0);
  EXPECT_EQ(undo.size(), steps + 2);
  EXPECT_TRUE(scene.selection().empty());
  ASSERT_TRUE(undo.undo());
  EXPECT_EQ(scene.selection(), std::vector<NodeId>{b});
}

TEST(UndoStack, IdsStayUniqueThroughUndo) {
  Scene scene;
  UndoStack undo(scene);
  const NodeId a = scene.add("a", std::monostate{});
  ASSERT_TRUE(undo.undo());
  EXPECT_FALSE(scene.contains(a));
  const NodeId b = scene.add("b", std::monostate{});  // drops the redo of "a"
  EXPECT_NE(a, b);
  EXPECT_FALSE(scene.contains(a));
  ASSERT_TRUE(undo.undo());
  ASSERT_TRUE(undo.redo());
  EXPECT_EQ(scene.find(b)->name, "b");
}

// "x" + std::to_string(n) trips a false -Wrestrict in GCC 12 (bug 105329); append instead.
std::string tag(char prefix, std::uint32_t n) {
  std::string s(1, prefix);
  s += std::to_string(n);
  return s;
}

TEST(UndoStack, RandomEditsUndoAndRedoExactly) {
  // A deterministic mix of edits; undoing everything gives back each intermediate state.
  Scene scene;
  UndoStack undo(scene);
  std::vector<std::vector<Node>> states{snapshot(scene)};
  std::uint32_t rng = 12345;
  auto next = [&](std::uint32_t n) {
    rng = rng * 1664525u + 1013904223u;
    return (rng >> 8) % n;
  };
  for (std::uint32_t i = 0; i < 200; ++i) {
    const std::vector<NodeId> ids = scene.order();
    const NodeId pick = ids.empty() ? 0 : ids[next(static_cast<std::uint32_t>(ids.size()))];
    const NodeId other = ids.empty() ? 0 : ids[next(static_cast<std::uint32_t>(ids.size()))];
    const std::size_t before = undo.size();
    switch (ids.empty() ? 0 : next(7)) {
      case 0:
        scene.add(tag('n', i), std::monostate{}, other);
        break;
      case 1:
        scene.remove(pick);
        break;
      case 2:
        scene.set_parent(pick, next(3) == 0 ? 0 : other);
        break;
      case 3:
        scene.set_transform(pick, at(float(next(5))));
        break;
      case 4:
        scene.select_only(pick);
        break;
      case 5:
        scene.set_name(pick, tag('r', next(4)));
        break;
      case 6: {
        undo.begin("group");
        scene.set_visible(pick, !scene.find(pick)->visible);
        scene.add(tag('g', i), std::monostate{}, pick);
        scene.set_parent(other, pick);
        undo.commit();
        break;
      }
    }
    ASSERT_TRUE(parents_first(scene)) << "after edit " << i;
    if (undo.size() != before) states.push_back(snapshot(scene));
  }
  ASSERT_EQ(states.size(), undo.size() + 1);
  for (std::size_t k = states.size() - 1; k > 0; --k) {
    ASSERT_TRUE(undo.undo());
    ASSERT_TRUE(parents_first(scene)) << "undo to state " << k - 1;
    ASSERT_TRUE(same_scene(states[k - 1], scene)) << "undo to state " << k - 1;
  }
  EXPECT_FALSE(undo.can_undo());
  for (std::size_t k = 1; k < states.size(); ++k) {
    ASSERT_TRUE(undo.redo());
    ASSERT_TRUE(parents_first(scene)) << "redo to state " << k;
    ASSERT_TRUE(same_scene(states[k], scene)) << "redo to state " << k;
  }
}

TEST(UndoStack, DestroyedStackDetachesFromScene) {
  Scene scene;
  {
    UndoStack undo(scene);
    scene.add("a", std::monostate{});
  }
  // Edits after the stack is gone must not call into it.
  const NodeId b = scene.add("b", std::monostate{});
  scene.set_name(b, "bee");
  EXPECT_EQ(scene.size(), 2u);
}

}  // namespace
}  // namespace ss
