// The viewport's transform gizmo driven through ImGui's input: a drag along the x arrow moves
// the selected node along x only, snapped when asked; the centre box scales uniformly; each
// drag is one undo step; a drag along a ring turns about its axis.
#include <gtest/gtest.h>

#include "support/gui_studio.hpp"

namespace ss {
namespace {

class TransformGizmoTest : public test::GuiStudioTest {
 protected:
  void SetUp() override {
    open("straight", Workspace::Capture);
    head_ = studio_->scene().first_of_kind(NodeKind::Mesh)->id;
    studio_->scene().select_only(head_);
    frame();
  }
  // A drag from `from` to `to` in screen pixels, in 10 steps.
  void drag(const Eigen::Vector2f& from, const Eigen::Vector2f& to) {
    frame(from.x(), from.y(), false);
    for (int i = 0; i <= 10; ++i) {
      const Eigen::Vector2f p = from + (to - from) * (static_cast<float>(i) / 10.f);
      frame(p.x(), p.y(), true);
    }
    frame(to.x(), to.y(), false);
  }
  const Transform& local() { return studio_->scene().find(head_)->local; }

  NodeId head_ = 0;
};

TEST_F(TransformGizmoTest, DragAlongTheXArrowMovesAlongXAsOneUndoStep) {
  const Eigen::Vector2f pivot = screen(Eigen::Vector3f::Zero());
  const Eigen::Vector2f x_dir = (screen(Eigen::Vector3f(0.01f, 0, 0)) - pivot).normalized();
  drag(pivot + 50.f * x_dir, pivot + 110.f * x_dir);
  EXPECT_GT(local().translation.x(), 0.01f);
  EXPECT_NEAR(local().translation.y(), 0.f, 1e-6f);
  EXPECT_NEAR(local().translation.z(), 0.f, 1e-6f);
  EXPECT_EQ(studio_->undo().undo_label(), "Move Head");
  studio_->undo().undo();
  EXPECT_TRUE(local() == Transform{});
}

TEST_F(TransformGizmoTest, SnappedMovesLandOnCentimetresAndTheCentreBoxScalesUniformly) {
  studio_->viewport().gizmo.snap = true;
  const Eigen::Vector2f pivot = screen(Eigen::Vector3f::Zero());
  const Eigen::Vector2f y_dir = (screen(Eigen::Vector3f(0, 0.01f, 0)) - pivot).normalized();
  drag(pivot + 40.f * y_dir, pivot + 97.f * y_dir);
  const float cm = local().translation.y() * 100.f;
  EXPECT_GT(cm, 0.5f);
  EXPECT_NEAR(cm, std::round(cm), 1e-3f);
  studio_->viewport().gizmo.mode = GizmoMode::Scale;
  studio_->viewport().gizmo.snap = false;
  const Eigen::Vector2f moved = screen(local().translation);
  drag(moved + Eigen::Vector2f(6, 6), moved + Eigen::Vector2f(18, 18));
  EXPECT_NEAR(local().scale.x(), 3.f, 0.1f);
  EXPECT_FLOAT_EQ(local().scale.x(), local().scale.y());
  EXPECT_FLOAT_EQ(local().scale.x(), local().scale.z());
  EXPECT_EQ(studio_->undo().undo_label(), "Scale Head");
  studio_->undo().undo();
  EXPECT_FLOAT_EQ(local().scale.x(), 1.f);
  EXPECT_EQ(studio_->undo().undo_label(), "Move Head");
}

TEST_F(TransformGizmoTest, DragAlongTheYRingTurnsAboutY) {
  studio_->viewport().gizmo.mode = GizmoMode::Rotate;
  // From above, so that the horizontal ring is seen as a ring and not edge-on.
  studio_->viewport().orbit.elevation = 0.6f;
  frame();
  // The ring's world radius, as the gizmo sizes it: 80 pixels along the longest-looking axis.
  const ViewportState& vp = studio_->viewport();
  const Eigen::Vector3f eye = vp.orbit.view(vp.width, vp.height).eye;
  const float probe = 0.01f * eye.norm();
  float longest = 0;
  for (int a = 0; a < 3; ++a)
    longest = std::max(
        longest,
        (screen(probe * Eigen::Vector3f::Unit(a)) - screen(Eigen::Vector3f::Zero())).norm() /
            probe);
  const float radius = 80.f / longest;
  // Points of the y ring (in the z-x plane) at two angles a quarter turn apart.
  const auto ring = [&](float t) {
    return screen(
        radius * (std::cos(t) * Eigen::Vector3f::UnitZ() + std::sin(t) * Eigen::Vector3f::UnitX()));
  };
  drag(ring(0.3f), ring(0.3f + 1.5708f));
  const Eigen::AngleAxisf turn(local().rotation);
  EXPECT_GT(std::abs(turn.axis().y()), 0.99f);
  EXPECT_NEAR(turn.angle(), 1.5708f, 0.25f);
  EXPECT_TRUE(local().translation.isZero());
  EXPECT_EQ(studio_->undo().undo_label(), "Rotate Head");
}

}  // namespace
}  // namespace ss
