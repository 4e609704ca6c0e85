// export_scene and export_strands: the preset table's axes and units, strands moved into a
// preset's axes (PLY, .hair info), the node filter and the errors that name the file.
#include "core/io/file_error.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/scene_export.hpp"
#include "core/io/strand_file.hpp"
#include "core/io/strand_ply.hpp"
#include "support/gltf_read.hpp"
#include "support/test_paths.hpp"
#include "support/tetra_scene.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <set>

namespace fs = std::filesystem;

namespace ss {
namespace {

Eigen::Vector3d to_file(const std::string& preset, const Eigen::Vector3d& p) {
  const Eigen::Matrix4d m = studio_to_file(*find_export_preset(preset));
  return (m * p.homogeneous()).head<3>();
}

TEST(SceneExport, PresetsMapStudioAxesToTheToolsAxes) {
  const Eigen::Vector3d p(1, 2, 3);  // metres, y up
  EXPECT_TRUE(to_file("studio", p).isApprox(p));
  EXPECT_TRUE(to_file("blender", p).isApprox(Eigen::Vector3d(1, -3, 2)));
  EXPECT_TRUE(to_file("unreal", p).isApprox(Eigen::Vector3d(100, -300, 200)));
  EXPECT_TRUE(to_file("maya", p).isApprox(Eigen::Vector3d(100, 200, 300)));
  EXPECT_TRUE(to_file("houdini", p).isApprox(p));
  EXPECT_EQ(find_export_preset("fbx"), nullptr);
  EXPECT_EQ(export_preset_names(), "studio, blender, unreal, maya or houdini");
  // Right-handed: the z-up rotation keeps the determinant positive.
  EXPECT_GT(studio_to_file(*find_export_preset("blender")).determinant(), 0);
}

StrandSetData one_strand() {
  StrandSetData s = StrandSetData::from_polylines({{{0.1f, 1.6f, 0.05f}, {0.1f, 1.4f, 0.08f}}});
  s.thickness = Eigen::VectorXf::Constant(2, 4e-5f);
  s.root_normals.resize(1, 3);
  s.root_normals << 0, 1, 0;
  return s;
}

TEST(SceneExport, StrandsInUnrealAxesAreCentimetresZUp) {
  const StrandSetData s = strands_in_file_axes(one_strand(), *find_export_preset("unreal"));
  EXPECT_NEAR(s.positions(0, 0), 10.f, 1e-4f);
  EXPECT_NEAR(s.positions(0, 1), -5.f, 1e-4f);
  EXPECT_NEAR(s.positions(0, 2), 160.f, 1e-3f);
  EXPECT_NEAR(s.thickness(0), 4e-3f, 1e-7f);
  EXPECT_NEAR(s.root_normals(0, 2), 1.f, 1e-6f);  // y up became z up, still unit length
}

TEST(SceneExport, PlyForBlenderHoldsZUpMetres) {
  const fs::path path = test::output_dir("scene_export") / "blender.ply";
  export_strands(path, one_strand(), "Hair", *find_export_preset("blender"));
  const StrandSetData back = read_strand_ply(path);
  EXPECT_NEAR(back.positions(0, 0), 0.1f, 1e-6f);
  EXPECT_NEAR(back.positions(0, 1), -0.05f, 1e-6f);
  EXPECT_NEAR(back.positions(0, 2), 1.6f, 1e-6f);
}

TEST(SceneExport, HairInfoNamesTheAxesItHolds) {
  const fs::path dir = test::output_dir("scene_export");
  export_strands(dir / "studio.hair", one_strand(), "Hair", export_presets().front());
  EXPECT_EQ(read_hair_file(dir / "studio.hair").info_text(), kStrandStudioHairInfo);
  export_strands(dir / "unreal.hair", one_strand(), "Hair", *find_export_preset("unreal"));
  EXPECT_EQ(read_hair_file(dir / "unreal.hair").info_text(),
            "Strand Studio strands for Unreal Engine: centimetres, z up");
}

TEST(SceneExport, NodeFilterKeepsTheNamedNodesAndWhatIsUnderThem) {
  Scene scene = test::tetra_and_hair_scene();
  const NodeId group = scene.add("Groom", std::monostate{});
  scene.add("Extra", std::make_shared<const StrandSetData>(one_strand()), group);
  SceneExportOptions options;
  options.nodes = {"Groom"};
  const auto ids = exported_nodes(scene, options);
  ASSERT_EQ(ids.size(), 2u);
  EXPECT_EQ(scene.find(ids[1])->name, "Extra");
  const fs::path path = test::output_dir("scene_export") / "filtered.glb";
  const ExportSummary s = export_scene(path, scene, options);
  EXPECT_EQ(s.strand_sets, 1u);
  EXPECT_EQ(s.meshes, 0u);
  const tinygltf::Model model = test::load_glb(path);
  ASSERT_EQ(model.nodes.size(), 1u);
  EXPECT_EQ(model.nodes[0].name, "Extra");
}

TEST(SceneExport, GltfRecordsThePresetAndKeepsItsOwnAxes) {
  Scene scene;
  scene.add("Hair", std::make_shared<const StrandSetData>(one_strand()));
  const fs::path path = test::output_dir("scene_export") / "unreal.glb";
  SceneExportOptions options;
  options.preset = *find_export_preset("unreal");
  export_scene(path, scene, options);
  const tinygltf::Model model = test::load_glb(path);
  EXPECT_EQ(model.asset.extras.Get("preset").Get<std::string>(), "unreal");
  EXPECT_EQ(model.asset.extras.Get("up").Get<std::string>(), "y");
  const tinygltf::Accessor& a =
      model.accessors[model.meshes[0].primitives[0].attributes.at("POSITION")];
  EXPECT_NEAR(a.maxValues[1], 1.6, 1e-6);  // still metres, y up
}

TEST(SceneExport, ErrorsNameTheFile) {
  const Scene scene = test::tetra_and_hair_scene();
  const fs::path dir = test::output_dir("scene_export");
  SceneExportOptions options;
  options.nodes = {"No such node"};
  try {
    export_scene(dir / "x.glb", scene, options);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("x.glb"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'No such node'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(export_scene(dir / "x.fbx", scene, {}), FileError);
  const fs::path missing = dir / "no-such-folder" / "x.glb";
  EXPECT_THROW(export_scene(missing, scene, {}), FileError);
  EXPECT_FALSE(fs::exists(missing.parent_path()));
  EXPECT_TRUE(is_scene_export_file("a.GLB"));
  EXPECT_TRUE(is_scene_export_file("a.usda"));
  EXPECT_FALSE(is_scene_export_file("a.hair"));
}

TEST(SceneExport, LabelledMeshesBecomeOnePrimitivePerRegionAndComeBackLabelled) {
  Scene scene = test::tetra_and_hair_scene();
  const NodeId tetra = scene.order().front();
  auto labelled = std::make_shared<MeshData>(*scene.find(tetra)->as<MeshData>());
  // Vertex 3 alone is face; faces 1, 2, 3 touch it once each (two scalp vertices: scalp).
  labelled->labels = {1, 1, 1, 4};
  scene.set_payload(tetra, std::shared_ptr<const MeshData>(labelled));
  EXPECT_EQ(labelled->face_labels(), (std::vector<std::uint8_t>{1, 1, 1, 1}));
  labelled->labels = {1, 4, 1, 4};  // faces with two face vertices are face
  EXPECT_EQ(labelled->face_labels(), (std::vector<std::uint8_t>{1, 4, 1, 4}));
  const fs::path path = test::output_dir("scene_export") / "labelled.glb";
  SceneExportOptions options;
  options.nodes = {"Tetra"};
  export_scene(path, scene, options);
  const tinygltf::Model model = test::load_glb(path);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 2u);
  std::set<std::string> materials;
  for (const auto& m : model.materials) materials.insert(m.name);
  EXPECT_EQ(materials, (std::set<std::string>{"scalp", "face"}));
  const MeshData back = read_mesh_file(path);
  EXPECT_EQ(back.mesh.n_vertices(), 4u);  // the primitives share their vertices
  EXPECT_EQ(back.mesh.n_faces(), 4u);
  EXPECT_EQ(back.labels, labelled->labels);
}

TEST(SceneExport, NamesKeepQuotesAndNonAsciiAndEmptySetsAreSaid) {
  Scene scene;
  const std::string name = "Fringe \"left\" – Ænne";
  scene.add(name, std::make_shared<const StrandSetData>(one_strand()));
  scene.add("Empty", std::make_shared<const StrandSetData>());
  StrandSetData dots = StrandSetData::from_polylines({{{0, 1, 0}}, {{0, 1, 0.1f}, {0, 0.9f, 0}}});
  scene.add("Dots", std::make_shared<const StrandSetData>(dots));
  const fs::path path = test::output_dir("scene_export") / "names.gltf";
  const ExportSummary s = export_scene(path, scene, {});
  EXPECT_EQ(s.strand_sets, 2u);
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_EQ(s.notes[0], "strand set 'Empty' is empty: left out");
  EXPECT_EQ(s.notes[1], "strand set 'Dots': 1 strands of one point have no segment: left out");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadASCIIFromFile(&model, &err, &warn, path.string())) << err;
  EXPECT_EQ(model.nodes[0].name, name);
}

}  // namespace
}  // namespace ss
