// Scene graph: stable ids, hierarchy and ordering, transforms, revisions, payload sharing,
// selection.
#include "core/scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

namespace ss {
namespace {

// Every node appears once in order(), after its parent.
::testing::AssertionResult parents_first(const Scene& scene) {
  std::set<NodeId> seen;
  if (scene.order().size() != scene.size())
    return ::testing::AssertionFailure()
           << "order() has " << scene.order().size() << " ids for " << scene.size() << " nodes";
  for (NodeId id : scene.order()) {
    const Node* node = scene.find(id);
    if (!node) return ::testing::AssertionFailure() << "order() lists missing node " << id;
    if (seen.count(id)) return ::testing::AssertionFailure() << "node " << id << " listed twice";
    if (node->parent != 0 && !seen.count(node->parent))
      return ::testing::AssertionFailure()
             << "node " << id << " precedes its parent " << node->parent;
    seen.insert(id);
  }
  return ::testing::AssertionSuccess();
}

std::shared_ptr<const MeshData> make_mesh() {
  return std::make_shared<const MeshData>();
}

std::shared_ptr<const StrandSetData> make_strands(std::size_t n) {
  return std::make_shared<const StrandSetData>(StrandSetData::uniform(n, 4));
}

Transform make_transform(float tx, float ty, float tz, float angle, const Eigen::Vector3f& axis,
                         float sx, float sy, float sz) {
  Transform t;
  t.translation = {tx, ty, tz};
  t.rotation = Eigen::Quaternionf(Eigen::AngleAxisf(angle, axis.normalized()));
  t.scale = {sx, sy, sz};
  return t;
}

TEST(Scene, KindFollowsPayload) {
  Scene scene;
  const NodeId g = scene.add("group", std::monostate{});
  const NodeId m = scene.add("mesh", make_mesh());
  const NodeId s = scene.add("strands", make_strands(2));
  const NodeId c = scene.add("rig", std::make_shared<const CameraRigData>());
  const NodeId i = scene.add("layer", std::make_shared<const ImageLayerData>());
  const NodeId p = scene.add("pose", std::make_shared<const PoseTrackData>());
  const NodeId gs = scene.add("guides", std::make_shared<const GuideSetData>());
  EXPECT_EQ(scene.find(g)->kind, NodeKind::Group);
  EXPECT_EQ(scene.find(m)->kind, NodeKind::Mesh);
  EXPECT_EQ(scene.find(s)->kind, NodeKind::StrandSet);
  EXPECT_EQ(scene.find(c)->kind, NodeKind::CameraRig);
  EXPECT_EQ(scene.find(i)->kind, NodeKind::ImageLayer);
  EXPECT_EQ(scene.find(p)->kind, NodeKind::PoseTrack);
  EXPECT_EQ(scene.find(gs)->kind, NodeKind::GuideSet);
  EXPECT_EQ(scene.find(m)->as<MeshData>(),
            std::get<std::shared_ptr<const MeshData>>(scene.find(m)->payload));
  EXPECT_EQ(scene.find(m)->as<StrandSetData>(), nullptr);
  EXPECT_EQ(scene.nodes_of_kind(NodeKind::Mesh), std::vector<NodeId>{m});
  ASSERT_NE(scene.first_of_kind(NodeKind::StrandSet), nullptr);
  EXPECT_EQ(scene.first_of_kind(NodeKind::StrandSet)->id, s);
  EXPECT_EQ(scene.find(s)->name, "strands");

  // Changing the payload's alternative changes the kind.
  scene.set_payload(g, make_mesh());
  EXPECT_EQ(scene.find(g)->kind, NodeKind::Mesh);
  EXPECT_EQ(scene.nodes_of_kind(NodeKind::Mesh), (std::vector<NodeId>{g, m}));
}

TEST(Scene, KindNamesRoundTrip) {
  for (NodeKind k : {NodeKind::Group, NodeKind::Mesh, NodeKind::StrandSet, NodeKind::GuideSet,
                     NodeKind::CameraRig, NodeKind::ImageLayer, NodeKind::PoseTrack}) {
    NodeKind parsed = NodeKind::Group;
    ASSERT_TRUE(parse_node_kind(node_kind_name(k), &parsed)) << node_kind_name(k);
    EXPECT_EQ(parsed, k);
  }
  NodeKind untouched = NodeKind::PoseTrack;
  EXPECT_FALSE(parse_node_kind("mesh", &untouched));
  EXPECT_FALSE(parse_node_kind("", &untouched));
  EXPECT_EQ(untouched, NodeKind::PoseTrack);
}

TEST(Scene, IdsAreStableAndNeverReused) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{});
  const NodeId c = scene.add("c", std::monostate{});
  EXPECT_NE(a, 0u);
  EXPECT_LT(a, b);
  EXPECT_LT(b, c);
  scene.remove(c);  // the highest id: a reusing allocator would hand it out again
  scene.remove(a);
  EXPECT_FALSE(scene.contains(a));
  EXPECT_FALSE(scene.contains(c));
  ASSERT_TRUE(scene.contains(b));
  EXPECT_EQ(scene.find(b)->name, "b");
  EXPECT_EQ(scene.find(b)->id, b);

  std::set<NodeId> used{a, b, c};
  for (int k = 0; k < 20; ++k) {
    const NodeId id = scene.add("n", std::monostate{});
    EXPECT_TRUE(used.insert(id).second) << "id " << id << " reused";
    if (k % 2 == 0) scene.remove(id);
  }

  // clear() forgets the nodes but not the id counter.
  const NodeId before_clear = scene.next_id();
  scene.clear();
  EXPECT_EQ(scene.size(), 0u);
  EXPECT_TRUE(scene.order().empty());
  const NodeId after_clear = scene.add("x", std::monostate{});
  EXPECT_GE(after_clear, before_clear);
  EXPECT_TRUE(used.insert(after_clear).second);

  // set_next_id only ever raises the counter.
  scene.set_next_id(3);
  EXPECT_GT(scene.add("y", std::monostate{}), after_clear);
  scene.set_next_id(1000);
  EXPECT_EQ(scene.add("z", std::monostate{}), 1000u);
}

TEST(Scene, AddUnderMissingParentGoesToRoot) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{}, 12345);
  EXPECT_EQ(scene.find(a)->parent, 0u);
}

TEST(Scene, RemoveTakesTheWholeSubtree) {
  Scene scene;
  const NodeId root = scene.add("root", std::monostate{});
  const NodeId keep = scene.add("keep", std::monostate{});
  const NodeId a = scene.add("a", std::monostate{}, root);
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId c = scene.add("c", std::monostate{}, root);
  const NodeId d = scene.add("d", std::monostate{}, keep);
  const NodeId e = scene.add("e", std::monostate{}, b);
  EXPECT_EQ(scene.children(root), (std::vector<NodeId>{a, c}));
  EXPECT_EQ(scene.children(0), (std::vector<NodeId>{root, keep}));

  scene.remove(a);
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{root, keep, c, d}));
  EXPECT_FALSE(scene.contains(b));
  EXPECT_FALSE(scene.contains(e));
  EXPECT_TRUE(parents_first(scene));

  scene.remove(root);
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{keep, d}));
  EXPECT_EQ(scene.size(), 2u);

  const std::uint64_t v = scene.version();
  scene.remove(root);  // already gone
  scene.remove(0);
  EXPECT_EQ(scene.version(), v);
}

TEST(Scene, SetParentRefusesCycles) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId c = scene.add("c", std::monostate{}, b);
  const NodeId other = scene.add("other", std::monostate{});

  const std::uint64_t v = scene.version();
  const std::uint64_t rev_a = scene.find(a)->revision;
  EXPECT_FALSE(scene.set_parent(a, a));
  EXPECT_FALSE(scene.set_parent(a, b));
  EXPECT_FALSE(scene.set_parent(a, c));
  EXPECT_FALSE(scene.set_parent(b, c));
  EXPECT_FALSE(scene.set_parent(a, 999));  // no such parent
  EXPECT_FALSE(scene.set_parent(999, a));  // no such node
  EXPECT_EQ(scene.find(a)->parent, 0u);
  EXPECT_EQ(scene.find(b)->parent, a);
  EXPECT_EQ(scene.version(), v);
  EXPECT_EQ(scene.find(a)->revision, rev_a);

  // Re-stating the current parent succeeds without a change.
  EXPECT_TRUE(scene.set_parent(b, a));
  EXPECT_EQ(scene.version(), v);

  EXPECT_TRUE(scene.set_parent(c, a));
  EXPECT_EQ(scene.find(c)->parent, a);
  EXPECT_TRUE(scene.set_parent(b, other));
  EXPECT_EQ(scene.find(b)->parent, other);
  EXPECT_TRUE(scene.set_parent(c, 0));
  EXPECT_EQ(scene.find(c)->parent, 0u);
  EXPECT_TRUE(parents_first(scene));
}

TEST(Scene, SetParentKeepsParentsFirst) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId a1 = scene.add("a1", std::monostate{}, a);
  const NodeId a2 = scene.add("a2", std::monostate{}, a1);
  const NodeId b = scene.add("b", std::monostate{});
  const NodeId b1 = scene.add("b1", std::monostate{}, b);
  const NodeId c = scene.add("c", std::monostate{});
  // Moving a's subtree under the later c must carry a1 and a2 along behind c.
  ASSERT_TRUE(scene.set_parent(a, c));
  EXPECT_TRUE(parents_first(scene));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{b, b1, c, a, a1, a2}));
  // Moving under an earlier node leaves the order alone.
  ASSERT_TRUE(scene.set_parent(a1, b));
  EXPECT_TRUE(parents_first(scene));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{b, b1, c, a, a1, a2}));
  EXPECT_EQ(scene.children(b), (std::vector<NodeId>{b1, a1}));
}

TEST(Scene, WorldMatrixComposesParents) {
  Scene scene;
  // Parent: translate (1, 2, 3), rotate 90 degrees about z, uniform scale 2.
  const Transform pt = make_transform(1, 2, 3, float(M_PI / 2), Eigen::Vector3f::UnitZ(), 2, 2, 2);
  // Child: translate (0, 1, 0), rotate 90 degrees about x, scale (1, 3, 1).
  const Transform ct = make_transform(0, 1, 0, float(M_PI / 2), Eigen::Vector3f::UnitX(), 1, 3, 1);
  const NodeId parent = scene.add("parent", std::monostate{}, 0, pt);
  const NodeId child = scene.add("child", std::monostate{}, parent, ct);
  const NodeId grandchild = scene.add("gc", std::monostate{}, child);

  // By hand: parent = T(1,2,3) Rz(90) S(2); Rz(90) maps x->y, y->-x.
  Eigen::Matrix4f p;
  p << 0, -2, 0, 1,  //
      2, 0, 0, 2,    //
      0, 0, 2, 3,    //
      0, 0, 0, 1;
  // child = T(0,1,0) Rx(90) S(1,3,1); Rx(90) maps y->z, z->-y.
  Eigen::Matrix4f c;
  c << 1, 0, 0, 0,  //
      0, 0, -1, 1,  //
      0, 3, 0, 0,   //
      0, 0, 0, 1;
  EXPECT_TRUE(scene.world_matrix(parent).isApprox(p, 1e-6f)) << scene.world_matrix(parent);
  EXPECT_TRUE(pt.matrix().isApprox(p, 1e-6f));
  EXPECT_TRUE(ct.matrix().isApprox(c, 1e-6f)) << ct.matrix();
  // world(child) = P * C, multiplied out by hand.
  Eigen::Matrix4f pc;
  pc << 0, 0, 2, -1,  //
      2, 0, 0, 2,     //
      0, 6, 0, 3,     //
      0, 0, 0, 1;
  EXPECT_TRUE(scene.world_matrix(child).isApprox(pc, 1e-6f)) << scene.world_matrix(child);
  EXPECT_TRUE(scene.world_matrix(grandchild).isApprox(pc, 1e-6f));

  // The child's local point (1, 1, 1) lands at P*C*(1,1,1,1) = (1, 4, 9).
  const Eigen::Vector4f w = scene.world_matrix(child) * Eigen::Vector4f(1, 1, 1, 1);
  EXPECT_NEAR(w.x(), 1.0f, 1e-5f);
  EXPECT_NEAR(w.y(), 4.0f, 1e-5f);
  EXPECT_NEAR(w.z(), 9.0f, 1e-5f);

  // Reparenting to the root leaves only the local transform.
  ASSERT_TRUE(scene.set_parent(child, 0));
  EXPECT_TRUE(scene.world_matrix(child).isApprox(c, 1e-6f));
  EXPECT_TRUE(scene.world_matrix(999).isApprox(Eigen::Matrix4f::Identity()));
}

TEST(Scene, RevisionBumpsOnEveryChangeOnly) {
  Scene scene;
  const NodeId a = scene.add("a", make_mesh());
  const NodeId other = scene.add("other", std::monostate{});
  std::uint64_t rev = scene.find(a)->revision;
  std::uint64_t ver = scene.version();
  const std::uint64_t other_rev = scene.find(other)->revision;
  EXPECT_GT(rev, 0u);

  // Each real change must raise both counters; each no-op must leave both alone.
  auto changed = [&](const char* what) {
    const std::uint64_t r = scene.find(a)->revision, v = scene.version();
    EXPECT_GT(r, rev) << what;
    EXPECT_GT(v, ver) << what;
    rev = r;
    ver = v;
  };
  auto unchanged = [&](const char* what) {
    EXPECT_EQ(scene.find(a)->revision, rev) << what;
    EXPECT_EQ(scene.version(), ver) << what;
  };

  scene.set_name(a, "renamed");
  changed("set_name");
  scene.set_name(a, "renamed");
  unchanged("same name");

  Transform t;
  t.translation = {0.1f, 0, 0};
  scene.set_transform(a, t);
  changed("set_transform");
  scene.set_transform(a, t);
  unchanged("same transform");

  scene.set_visible(a, false);
  changed("set_visible");
  scene.set_visible(a, false);
  unchanged("same visibility");

  scene.set_selected(a, true);
  changed("set_selected");
  scene.set_selected(a, true);
  unchanged("same selection");

  const auto mesh = make_mesh();
  scene.set_payload(a, mesh);
  changed("set_payload");
  scene.set_payload(a, mesh);
  unchanged("same payload pointer");
  scene.set_payload(a, make_mesh());
  changed("new payload with equal content");

  ASSERT_TRUE(scene.set_parent(a, other));
  changed("set_parent");
  ASSERT_TRUE(scene.set_parent(a, other));
  unchanged("same parent");

  scene.set_name(999, "ghost");
  scene.set_visible(999, false);
  unchanged("edits of a missing node");

  // Other nodes are not touched by edits of `a`.
  EXPECT_EQ(scene.find(other)->revision, other_rev);

  // restore() always refreshes the revision, even to an equal state.
  const Node copy = *scene.find(a);
  scene.restore(a, copy);
  changed("restore");
}

TEST(Scene, RevisionsAreUniqueAcrossScenes) {
  // Revisions come from one process-wide counter, so a renderer cache keyed on (id, revision)
  // cannot confuse a reloaded scene with the old one.
  Scene s1, s2;
  const NodeId a = s1.add("a", std::monostate{});
  const NodeId b = s2.add("b", std::monostate{});
  EXPECT_EQ(a, b);
  EXPECT_NE(s1.find(a)->revision, s2.find(b)->revision);
}

TEST(Scene, VersionIsMonotonic) {
  Scene scene;
  std::uint64_t last = scene.version();
  auto step = [&] {
    EXPECT_GT(scene.version(), last);
    last = scene.version();
  };
  const NodeId a = scene.add("a", std::monostate{});
  step();
  const NodeId b = scene.add("b", std::monostate{}, a);
  step();
  scene.set_name(b, "bee");
  step();
  scene.select_only(b);
  step();
  ASSERT_TRUE(scene.set_parent(b, 0));
  step();
  scene.restore(a, std::nullopt);
  step();
  scene.remove(b);
  step();
  scene.clear();
  step();
}

TEST(Scene, PayloadSnapshotsAreShared) {
  Scene scene;
  const auto strands = make_strands(3);
  const NodeId a = scene.add("a", strands);
  // The scene holds the very object the caller made, no copy.
  EXPECT_EQ(scene.find(a)->as<StrandSetData>().get(), strands.get());
  EXPECT_EQ(strands.use_count(), 2);

  // A reader keeps its snapshot alive and unchanged across an edit.
  const std::shared_ptr<const StrandSetData> reader = scene.find(a)->as<StrandSetData>();
  auto edited = std::make_shared<StrandSetData>(*reader);
  edited->positions.setOnes();
  scene.set_payload(a, std::shared_ptr<const StrandSetData>(edited));
  EXPECT_EQ(reader.get(), strands.get());
  EXPECT_EQ(reader->positions.sum(), 0.0f);
  EXPECT_EQ(scene.find(a)->as<StrandSetData>()->positions.sum(), 12.0f * 3);

  // A copy of the node state (what undo keeps) shares the payload too.
  const Node copy = *scene.find(a);
  EXPECT_EQ(copy.as<StrandSetData>().get(), edited.get());
  scene.restore(a, copy);
  EXPECT_EQ(scene.find(a)->as<StrandSetData>().get(), edited.get());
}

TEST(Scene, RestoreReinstatesAndRemoves) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  Node saved = *scene.find(b);
  scene.restore(b, std::nullopt);
  EXPECT_FALSE(scene.contains(b));
  EXPECT_EQ(scene.order(), std::vector<NodeId>{a});

  saved.name = "b again";
  saved.id = 777;  // restore keeps the id it is given, not the one in the state
  scene.restore(b, saved);
  ASSERT_TRUE(scene.contains(b));
  EXPECT_EQ(scene.find(b)->id, b);
  EXPECT_EQ(scene.find(b)->name, "b again");
  EXPECT_FALSE(scene.contains(777));
  EXPECT_TRUE(parents_first(scene));

  // Id 0 is the root sentinel and never becomes a node.
  const std::uint64_t v = scene.version();
  scene.restore(0, saved);
  EXPECT_FALSE(scene.contains(0));
  EXPECT_EQ(scene.version(), v);
  scene.remove(0);
  EXPECT_TRUE(scene.contains(a));

  // Restoring a high id raises the id counter so it is never handed out again.
  Node far = saved;
  far.parent = 0;
  scene.restore(50, far);
  EXPECT_GT(scene.add("next", std::monostate{}), 50u);
}

TEST(Scene, RestoreChildBeforeParentKeepsParentsFirst) {
  // A loader (or an undo) may install a child before its parent; order() must still list the
  // parent first once both exist.
  Scene source;
  const NodeId p = source.add("p", std::monostate{});
  const NodeId c = source.add("c", std::monostate{}, p);
  const NodeId gc = source.add("gc", std::monostate{}, c);
  Scene scene;
  scene.restore(gc, *source.find(gc));
  scene.restore(c, *source.find(c));
  scene.restore(p, *source.find(p));
  EXPECT_TRUE(parents_first(scene));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{p, c, gc}));
  // Nothing hangs or throws on the transiently dangling parent.
  EXPECT_TRUE(scene.world_matrix(gc).isApprox(Eigen::Matrix4f::Identity()));

  // Restoring an existing node under a later parent moves it (and its subtree) behind it.
  const NodeId late = scene.add("late", std::monostate{});
  Node moved = *scene.find(c);
  moved.parent = late;
  scene.restore(c, moved);
  EXPECT_TRUE(parents_first(scene));
  EXPECT_EQ(scene.order(), (std::vector<NodeId>{p, late, c, gc}));
}

TEST(Scene, DanglingParentDoesNotBreakQueries) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  Node orphan = *scene.find(a);
  orphan.parent = 4242;  // e.g. a damaged project file
  orphan.local.translation = {1, 0, 0};
  scene.restore(a, orphan);
  const NodeId b = scene.add("b", std::monostate{});
  EXPECT_TRUE(scene.set_parent(b, a));
  EXPECT_FALSE(scene.set_parent(a, b));
  const Eigen::Vector4f w = scene.world_matrix(b) * Eigen::Vector4f(0, 0, 0, 1);
  EXPECT_NEAR(w.x(), 1.0f, 1e-6f);
  scene.remove(a);
  EXPECT_EQ(scene.size(), 0u);
}

TEST(Scene, Selection) {
  Scene scene;
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId c = scene.add("c", std::monostate{});
  EXPECT_TRUE(scene.selection().empty());

  scene.set_selected(c, true);
  scene.set_selected(a, true);
  EXPECT_EQ(scene.selection(), (std::vector<NodeId>{a, c}));  // in order(), not click order

  const std::uint64_t rev_b = scene.find(b)->revision;
  const std::uint64_t rev_a = scene.find(a)->revision;
  scene.select_only(b);
  EXPECT_EQ(scene.selection(), std::vector<NodeId>{b});
  EXPECT_GT(scene.find(a)->revision, rev_a);
  EXPECT_GT(scene.find(b)->revision, rev_b);

  // select_only of the already sole selection changes nothing.
  const std::uint64_t v = scene.version();
  scene.select_only(b);
  EXPECT_EQ(scene.version(), v);

  scene.set_selected(b, false);
  EXPECT_TRUE(scene.selection().empty());
  scene.select_only(a);
  scene.select_only(0);
  EXPECT_TRUE(scene.selection().empty());

  // Removing a selected node removes it from the selection.
  scene.select_only(b);
  scene.remove(a);
  EXPECT_TRUE(scene.selection().empty());
}

// Counts before/after notifications so tests can see how mutations are grouped.
class CountingObserver : public SceneObserver {
 public:
  void before_change(NodeId id) override {
    ++before[id];
    ++open;
  }
  void after_change() override {
    ++after;
    EXPECT_GT(open, 0);
    open = 0;
  }
  std::unordered_map<NodeId, int> before;
  int after = 0;
  int open = 0;
};

TEST(Scene, ObserverSeesEachMutationOnce) {
  Scene scene;
  CountingObserver obs;
  scene.set_observer(&obs);
  const NodeId a = scene.add("a", std::monostate{});
  const NodeId b = scene.add("b", std::monostate{}, a);
  const NodeId c = scene.add("c", std::monostate{});
  EXPECT_EQ(obs.after, 3);
  scene.set_selected(a, true);
  scene.set_selected(c, true);
  obs = CountingObserver{};

  // One select_only is one mutation, announcing every node whose flag flips.
  scene.select_only(b);
  EXPECT_EQ(obs.after, 1);
  EXPECT_EQ(obs.before.size(), 3u);

  obs = CountingObserver{};
  scene.remove(a);  // a and b go in one mutation
  EXPECT_EQ(obs.after, 1);
  EXPECT_EQ(obs.before[a], 1);
  EXPECT_EQ(obs.before[b], 1);

  obs = CountingObserver{};
  scene.set_name(c, "c");  // no-op: no notification at all
  EXPECT_EQ(obs.after, 0);
  EXPECT_TRUE(obs.before.empty());
  scene.set_observer(nullptr);
}

}  // namespace
}  // namespace ss
