// The studio's import command: each import is one undo step that undo takes back exactly, a
// failed import changes nothing and says why, dropped files go through the same dialog as
// File > Import, and guides bind to the mesh under their roots.
#include <gtest/gtest.h>

#include "app/gui_frame.hpp"
#include "app/studio.hpp"
#include "app/window.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/strand_file.hpp"
#include "support/fake_engine.hpp"
#include "support/test_paths.hpp"

namespace ss {
namespace {

namespace fs = std::filesystem;

fs::path out(const std::string& name) {
  return test::output_dir("studio_import") / name;
}

void finish_jobs(Studio& studio) {
  for (int i = 0; i < 4; ++i) {
    studio.jobs().wait_all();
    studio.tick(0.0, false);
  }
}

// What undo must give back: every node's id, name, parent, flags, transform and payload.
std::vector<std::string> scene_state(const Scene& scene) {
  std::vector<std::string> rows;
  for (NodeId id : scene.order()) {
    const Node& n = *scene.find(id);
    const void* payload = std::visit(
        [](const auto& p) -> const void* {
          if constexpr (std::is_same_v<std::decay_t<decltype(p)>, std::monostate>)
            return nullptr;
          else
            return p.get();
        },
        n.payload);
    char row[256];
    std::snprintf(row, sizeof row, "%llu %s %llu %d %d %p %g %g %g",
                  static_cast<unsigned long long>(id), n.name.c_str(),
                  static_cast<unsigned long long>(n.parent), n.visible, n.selected, payload,
                  n.local.translation.x(), n.local.translation.y(), n.local.translation.z());
    rows.push_back(row);
  }
  return rows;
}

bool has_error_with(const Studio& studio, const std::string& a, const std::string& b) {
  for (const Message& m : studio.messages())
    if (m.level == Message::Error && m.text.find(a) != std::string::npos &&
        m.text.find(b) != std::string::npos)
      return true;
  return false;
}

// The demo head's mesh in millimetres, as a scanner would write it.
fs::path write_head_mm(Studio& studio, const std::string& name) {
  MeshData mm = *studio.scene().first_of_kind(NodeKind::Mesh)->as<MeshData>();
  for (const auto v : mm.mesh.vertices()) mm.mesh.set_point(v, mm.mesh.point(v) * 1000.f);
  write_mesh_file(out(name), mm);
  return out(name);
}

TEST(StudioImport, ImportIsOneUndoStepThatUndoTakesBack) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  studio.load_demo_now("straight");
  const fs::path file = write_head_mm(studio, "scan_mm.ply");
  const auto before = scene_state(studio.scene());
  const std::size_t steps = studio.undo().size();
  studio.import_file(file, {});
  finish_jobs(studio);
  ASSERT_EQ(studio.scene().size(), before.size() + 1);
  EXPECT_EQ(studio.undo().size(), steps + 1);
  EXPECT_EQ(studio.undo().undo_label(), "Import scan_mm");
  const Node& added = *studio.scene().find(studio.scene().order().back());
  EXPECT_EQ(added.kind, NodeKind::Mesh);
  EXPECT_TRUE(added.selected);
  const auto mesh = added.as<MeshData>();
  const auto head = studio.scene().first_of_kind(NodeKind::Mesh)->as<MeshData>();
  EXPECT_NEAR(mesh->mesh.point(TriMesh::VertexHandle(5))[1],
              head->mesh.point(TriMesh::VertexHandle(5))[1], 1e-6f);  // millimetres -> metres
  ASSERT_TRUE(studio.undo().undo());
  EXPECT_EQ(scene_state(studio.scene()), before);
}

TEST(StudioImport, FailedImportChangesNothing) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  studio.load_demo_now("straight");
  std::vector<std::uint8_t> stl(84 + 50, 0);
  stl[80] = 3;  // says three triangles, holds one
  write_file_atomic(out("cut.stl"), std::span<const std::uint8_t>(stl));
  const std::uint64_t version = studio.scene().version();
  const std::size_t nodes = studio.scene().size();
  studio.import_file(out("cut.stl"), {});
  finish_jobs(studio);
  EXPECT_EQ(studio.scene().version(), version);
  EXPECT_EQ(studio.scene().size(), nodes);
  EXPECT_TRUE(has_error_with(studio, "cut.stl", "truncated"));
  std::string error;
  EXPECT_FALSE(studio.import_now(out("missing.obj"), {}, 0, &error));
  EXPECT_NE(error.find("missing.obj"), std::string::npos);
  EXPECT_EQ(studio.scene().version(), version);
}

TEST(StudioImport, DroppedFilesGoThroughTheImportDialog) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  studio.new_scene();
  Studio demo(engine, {});
  demo.load_demo_now("straight");
  const fs::path mesh = write_head_mm(demo, "dropped_mm.ply");
  write_strands(out("dropped.hair"),
                StrandSetData::from_polylines(
                    {{{0, 0, 0}, {0, 0, -0.1f}}, {{0.01f, 0, 0}, {0.01f, 0, -0.1f}}}));
  const std::string a = mesh.string(), b = out("dropped.hair").string();
  const char* paths[] = {a.c_str(), b.c_str()};
  drop_files(studio, 2, paths);
  finish_jobs(studio);
  ImportDialogState& dialog = studio.import_dialog();
  ASSERT_TRUE(dialog.open);
  EXPECT_EQ(dialog.preview.path, mesh);
  EXPECT_EQ(dialog.as, ImportKind::Mesh);
  EXPECT_FLOAT_EQ(dialog.preview.guess.scale, 0.001f);
  ASSERT_EQ(dialog.waiting.size(), 1u);
  // What the dialog's Import button does.
  studio.import_file(dialog.preview.path, dialog.options(), dialog.bind_mesh);
  dialog.open = false;
  finish_jobs(studio);
  ASSERT_TRUE(dialog.open);
  EXPECT_EQ(dialog.preview.path, out("dropped.hair"));
  EXPECT_EQ(dialog.preview.detected, ImportKind::Strands);
  EXPECT_EQ(dialog.preview.strands, 2u);
  dialog.units = ImportDialogState::Metres;
  dialog.up = ImportDialogState::ZUp;
  studio.import_file(dialog.preview.path, dialog.options(), dialog.bind_mesh);
  dialog.open = false;
  finish_jobs(studio);
  EXPECT_EQ(studio.scene().nodes_of_kind(NodeKind::Mesh).size(), 1u);
  ASSERT_EQ(studio.scene().nodes_of_kind(NodeKind::StrandSet).size(), 1u);
  const auto strands = studio.scene()
                           .find(studio.scene().nodes_of_kind(NodeKind::StrandSet)[0])
                           ->as<StrandSetData>();
  EXPECT_NEAR(strands->positions(1, 1), -0.1f, 1e-6f);  // z up: the tip 0.1 below in z, now in y
  EXPECT_EQ(studio.undo().size(), 2u);
}

TEST(StudioImport, GuidesBindToTheNearestMesh) {
  test::FakeEngine engine;
  Studio studio(engine, {});
  studio.load_demo_now("straight");
  const Node& head = *studio.scene().first_of_kind(NodeKind::Mesh);
  const auto mesh = head.as<MeshData>();
  const Eigen::Matrix4f world = studio.scene().world_matrix(head.id);
  std::vector<std::vector<Eigen::Vector3f>> lines;
  for (int v : {3, 30, 300}) {
    const auto& q = mesh->mesh.point(TriMesh::VertexHandle(v));
    const Eigen::Vector3f root = (world * Eigen::Vector4f(q[0], q[1], q[2], 1)).head<3>();
    lines.push_back({root, root + Eigen::Vector3f(0, -0.05f, 0)});
  }
  lines.push_back({Eigen::Vector3f(0, 3, 0), Eigen::Vector3f(0, 2.9f, 0)});
  write_strands(out("guides.data"), StrandSetData::from_polylines(lines));
  ImportOptions options;
  options.as = ImportKind::Guides;
  options.scale = 1.f;
  options.up = 'y';
  std::string error;
  ASSERT_TRUE(studio.import_now(out("guides.data"), options, 0, &error)) << error;
  const Node& added = *studio.scene().find(studio.scene().order().back());
  ASSERT_EQ(added.kind, NodeKind::GuideSet);
  const auto guides = added.as<GuideSetData>();
  EXPECT_EQ(guides->mesh, head.id);
  EXPECT_EQ(guides->root_faces[3], -1);
  EXPECT_GE(guides->root_faces[0], 0);
  EXPECT_EQ(studio.messages().back().level, Message::Warning);
  EXPECT_NE(studio.messages().back().text.find("1 guide roots"), std::string::npos);
}

// The dialog as the window draws it, for every kind (guides list the meshes to bind to).
TEST(StudioImport, DialogDrawsForEveryKind) {
  ImGuiContext* gui = create_gui_context();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  {
    test::FakeEngine engine;
    Studio studio(engine, {});
    studio.load_demo_now("straight");
    const fs::path file = write_head_mm(studio, "drawn_mm.ply");
    const auto frame = [&] {
      ImGuiIO& io = ImGui::GetIO();
      io.DisplaySize = ImVec2(1280, 720);
      io.DeltaTime = 1.f / 60.f;
      ImGui::NewFrame();
      studio.build_ui();
      ImGui::Render();
      studio.jobs().wait_all();
      studio.tick(0.0, false);
    };
    studio.request_import({file});
    for (int i = 0; i < 3; ++i) frame();
    ImportDialogState& dialog = studio.import_dialog();
    ASSERT_TRUE(dialog.open);
    for (ImportKind kind : {ImportKind::Mesh, ImportKind::Strands, ImportKind::Guides}) {
      dialog.as = kind;
      dialog.units = ImportDialogState::CustomScale;
      frame();
      frame();
    }
    EXPECT_TRUE(dialog.open);
    const std::size_t nodes = studio.scene().size();
    dialog.open = false;  // Cancel
    frame();
    EXPECT_EQ(studio.scene().size(), nodes);
  }
  ImGui::DestroyContext(gui);
}

}  // namespace
}  // namespace ss
