// The Groom tools driven through ImGui's input, as a user would: a recorded drag across the head
// draws a guide rooted on the scalp; Move drags a control point; undo takes both back.
#include <gtest/gtest.h>

#include "app/workspaces/groom_workspace.hpp"
#include "core/groom/guide_edit.hpp"
#include "support/gui_studio.hpp"

namespace ss {
namespace {

class GroomToolsTest : public test::GuiStudioTest {
 protected:
  void SetUp() override { open("straight", Workspace::Groom); }
  std::shared_ptr<const GuideSetData> guides() {
    return studio_->scene().first_of_kind(NodeKind::GuideSet)->as<GuideSetData>();
  }
};

TEST_F(GroomToolsTest, RecordedDragDrawsAGuideOnTheScalp) {
  const std::size_t before = guides()->curves.strand_count();
  // The drag: from the crown down the right side of the head (facing the default orbit camera),
  // sampled as mouse positions, recorded in world space so it lands on the head at any size.
  std::vector<Eigen::Vector2f> drag;
  for (int i = 0; i <= 24; ++i) {
    const float t = static_cast<float>(i) / 24.f;
    drag.push_back(screen(Eigen::Vector3f(0.01f + 0.072f * t, 0.112f - 0.122f * t, 0.01f)));
  }
  studio_->module<GroomWorkspace>().state().tool = GroomTool::Draw;
  frame(drag[0].x(), drag[0].y(), false);
  for (const Eigen::Vector2f& p : drag) frame(p.x(), p.y(), true);
  frame(drag.back().x(), drag.back().y(), false);
  frame(drag.back().x(), drag.back().y(), false);

  auto g = guides();
  ASSERT_EQ(g->curves.strand_count(), before + 1);
  const std::size_t index = before;
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().guide, static_cast<int>(index));
  EXPECT_EQ(g->curves.strand_size(index),
            static_cast<std::uint32_t>(studio_->module<GroomWorkspace>().state().points));
  // Rooted on a scalp face of the head.
  const auto head = studio_->scene().find(g->mesh)->as<MeshData>();
  ASSERT_GE(g->root_faces[index], 0);
  for (auto v : head->mesh.fv_range(head->mesh.face_handle(g->root_faces[index])))
    EXPECT_EQ(head->labels[static_cast<std::size_t>(v.idx())],
              static_cast<std::uint8_t>(RegionLabel::Scalp));
  // The stroke followed the head: every point but the root is off the surface and outside it.
  geom::SurfaceQuery surface(geom::scene_surfaces(studio_->scene()));
  const groom::Polyline curve = groom::guide_curve(*g, index);
  for (std::size_t i = 1; i < curve.size(); ++i) {
    const float d = surface.signed_distance(curve[i]);
    EXPECT_GT(d, 0.0015f) << "point " << i;
    EXPECT_LT(d, 0.02f) << "point " << i;
  }
  EXPECT_GT((curve.back() - curve.front()).norm(), 0.08f);
  EXPECT_EQ(studio_->undo().undo_label(), "Draw guide");
  studio_->undo().undo();
  EXPECT_EQ(guides()->curves.strand_count(), before);
}

TEST_F(GroomToolsTest, MoveDragsAControlPointAsOneUndoStep) {
  auto g = guides();
  const groom::Polyline curve = groom::guide_curve(*g, 3);
  const std::size_t k = curve.size() / 2;
  const Eigen::Vector2f from = screen(curve[k]);
  studio_->module<GroomWorkspace>().state().tool = GroomTool::Move;
  frame(from.x(), from.y(), false);
  frame(from.x(), from.y(), true);
  for (int i = 1; i <= 10; ++i) frame(from.x() + 3.f * i, from.y(), true);
  frame(from.x() + 30.f, from.y(), false);
  EXPECT_EQ(studio_->module<GroomWorkspace>().state().guide, 3);
  const groom::Polyline moved = groom::guide_curve(*guides(), 3);
  EXPECT_EQ(moved.front(), curve.front());  // the root stays
  EXPECT_GT((moved[static_cast<std::size_t>(studio_->module<GroomWorkspace>().state().point)] -
             curve[static_cast<std::size_t>(studio_->module<GroomWorkspace>().state().point)])
                .norm(),
            0.005f);
  EXPECT_EQ(studio_->undo().undo_label(), "Move guide point");
  studio_->undo().undo();
  EXPECT_EQ(groom::guide_curve(*guides(), 3), curve);
}

}  // namespace
}  // namespace ss
