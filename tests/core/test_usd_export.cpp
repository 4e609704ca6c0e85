#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/usd_export.hpp"
#include "core/io/usda_text.hpp"
#include "support/test_paths.hpp"
#include "support/tetra_scene.hpp"
#include "support/usda_grammar.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace ss {
namespace {

using test::usda::Attribute;
using test::usda::Layer;
using test::usda::Prim;
using test::usda::Value;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Layer parse_file(const fs::path& path) {
  return test::usda::parse(read_text(path));
}

std::vector<std::string> listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<double> numbers(const Value& v) {
  std::vector<double> out;
  if (v.kind == Value::Number) return {v.number};
  for (const Value& item : v.items) {
    const auto inner = numbers(item);
    out.insert(out.end(), inner.begin(), inner.end());
  }
  return out;
}

std::vector<Eigen::Vector3d> tuples(const Value& v) {
  std::vector<Eigen::Vector3d> out;
  for (const Value& item : v.items) {
    const auto n = numbers(item);
    out.emplace_back(n.at(0), n.at(1), n.at(2));
  }
  return out;
}

// A matrix4d value (USD's row-vector layout) as a matrix acting on column vectors.
Eigen::Matrix4d matrix(const Value& v) {
  const auto n = numbers(v);
  Eigen::Matrix4d m;
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < 4; ++col) m(col, row) = n.at(static_cast<std::size_t>(row * 4 + col));
  return m;
}

Eigen::Matrix4d local_matrix(const Prim& p) {
  const Attribute* a = p.attribute("xformOp:transform");
  if (!a || !a->value) return Eigen::Matrix4d::Identity();
  return matrix(*a->value);
}

// The composed transform of the prim at `path` (time samples ignored).
Eigen::Matrix4d world_matrix(const Layer& layer, const std::string& path) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (std::size_t slash = path.find('/', 1);; slash = path.find('/', slash + 1)) {
    const Prim* p = layer.find(path.substr(0, slash));
    EXPECT_TRUE(p) << path;
    if (!p) break;
    m = m * local_matrix(*p);
    if (slash == std::string::npos) break;
  }
  return m;
}

Eigen::Vector3d apply(const Eigen::Matrix4d& m, const Eigen::Vector3d& p) {
  return (m * p.homogeneous()).head<3>();
}

std::string studio_name(const Prim& p) {
  const auto it = p.metadata.find("customData");
  if (it == p.metadata.end()) return {};
  for (const auto& [key, value] : it->second.dict)
    if (key == "string name") return value.text;
  return {};
}

std::string interpolation(const Attribute& a) {
  const auto it = a.metadata.find("interpolation");
  return it == a.metadata.end() ? std::string() : it->second.text;
}

fs::path out_path(const std::string& name) {
  return test::own_output_dir("usd_export") / name;
}

Camera front_camera(const std::string& name, double cx) {
  Camera c;
  c.name = name;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = cx;
  c.cy = 240;
  // At (0, 0, 2) looking down -z at the origin, image y down = world -y: a world-to-camera
  // rotation of 180° about x.
  c.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  c.translation = -(c.rotation * Eigen::Vector3d(0, 0, 2));
  return c;
}

// The tetrahedron with labels (corners scalp, scalp, face, body), the two-strand hair 1 m up,
// two guides bound to the tetrahedron and a rig of two cameras.
Scene make_scene() {
  Scene scene = test::tetra_and_hair_scene();
  const NodeId tetra = scene.order()[0];
  auto mesh = std::make_shared<MeshData>(*scene.find(tetra)->as<MeshData>());
  mesh->labels = {1, 1, 4, 3};
  mesh->display_color = std::array<float, 3>{0.8f, 0.7f, 0.6f};
  scene.set_payload(tetra, std::shared_ptr<const MeshData>(mesh));
  auto guides = std::make_shared<GuideSetData>();
  guides->curves = StrandSetData::from_polylines(
      {{{0.2f, 0.2f, 0}, {0.2f, 0.3f, 0}, {0.2f, 0.4f, 0}}, {{0.3f, 0.2f, 0}, {0.3f, 0.3f, 0}}});
  guides->mesh = tetra;
  guides->root_faces = {0, 0};
  guides->root_barycentric = PointMatrix::Constant(2, 3, 1.f / 3);
  guides->guide_colors = PointMatrix::Constant(2, 3, 0.25f);
  scene.add("Guides", std::shared_ptr<const GuideSetData>(guides));
  auto rig = std::make_shared<CameraRigData>();
  rig->cameras = {front_camera("front", 320), front_camera("shifted", 330)};
  scene.add("Cameras", std::shared_ptr<const CameraRigData>(rig));
  return scene;
}

NodeId node_named(const Scene& scene, const std::string& name) {
  for (NodeId id : scene.order())
    if (scene.find(id)->name == name) return id;
  return 0;
}

SceneExportOptions preset(const std::string& name) {
  SceneExportOptions o;
  o.preset = *find_export_preset(name);
  return o;
}

BakedAnimation make_animation(const Scene& scene, int frames) {
  BakedAnimation a;
  a.frames_per_second = 24;
  a.rigid_nodes = {node_named(scene, "Tetra")};
  a.replaces = node_named(scene, "Hair");
  const NodeId hair = a.replaces;
  StrandSetData rest = *scene.find(hair)->as<StrandSetData>();
  const Eigen::Matrix4f world = scene.world_matrix(hair);
  for (Eigen::Index i = 0; i < rest.positions.rows(); ++i)
    rest.positions.row(i) =
        (world * rest.positions.row(i).transpose().homogeneous()).head<3>().transpose();
  for (int f = 0; f < frames; ++f) {
    a.rotations.push_back(
        Eigen::Quaternionf(Eigen::AngleAxisf(0.2f * f, Eigen::Vector3f::UnitY())));
    a.translations.push_back(Eigen::Vector3f(0, 0.01f * f, 0));
    auto frame = std::make_shared<StrandSetData>(rest);
    frame->positions.array() += 0.05f * f;
    a.strand_frames.push_back(frame);
  }
  return a;
}

// --- the grammar checker itself ----------------------------------------------------------------

TEST(UsdaGrammar, AcceptsExamplesOfTheSpecification) {
  // The shapes of the USD documentation's examples: the "hello world" layer, a translated
  // sphere, list-edited metadata, time samples, relationships, connections, dictionaries and
  // triple-quoted docs.
  const char* hello = R"(#usda 1.0

def Xform "hello"
{
    def Sphere "world"
    {
    }
}
)";
  EXPECT_NO_THROW(test::usda::parse(hello));
  const char* full = R"(#usda 1.0
(
    """A layer doc
    on two lines"""
    defaultPrim = "hello"
    metersPerUnit = 0.01
    upAxis = "Z"
    startTimeCode = 1
    endTimeCode = 24
    customLayerData = {
        string author = "someone"
        dictionary nested = {
            int count = 3
        }
    }
)

def Xform "hello" (
    kind = "component"
    prepend apiSchemas = ["MaterialBindingAPI"]
)
{
    double3 xformOp:translate.timeSamples = {
        1: (0, 0, 0),
        24: (0, 10.5, -2e-3),
    }
    uniform token[] xformOpOrder = ["xformOp:translate"]
    rel material:binding = </hello/Looks/Red>

    def Sphere "world"
    {
        float3[] extent = [(-2, -2, -2), (2, 2, 2)]
        color3f[] primvars:displayColor = [(0, 0, 1)] (interpolation = "constant")
        double radius = 2
        custom string note = 'single \'quoted\' \x41'
    }

    def Scope "Looks"
    {
        def Material "Red"
        {
            token outputs:surface.connect = </hello/Looks/Red/Shader.outputs:surface>
        }
    }
}

over "elsewhere"
{
    matrix4d xformOp:transform = ( (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1) )
}
)";
  const Layer l = test::usda::parse(full);
  EXPECT_EQ(l.metadata.at("doc").text, "A layer doc\n    on two lines");
  EXPECT_EQ(l.metadata.at("defaultPrim").text, "hello");
  const Prim* hello_prim = l.find("/hello");
  ASSERT_TRUE(hello_prim);
  EXPECT_EQ(hello_prim->attribute("xformOp:translate")->samples.size(), 2u);
  EXPECT_TRUE(hello_prim->metadata.count("prepend apiSchemas"));
  EXPECT_EQ(l.find("/hello/world")->attribute("note")->value->text, "single 'quoted' A");
  EXPECT_EQ(l.prims.size(), 2u);
}

TEST(UsdaGrammar, RejectsWhatTheFormatDoesNotAllow) {
  const std::vector<std::string> bad = {
      "#usda 2.0\n",                                                  // other version
      "def Xform \"a\" {}\n",                                         // no header
      "#usda 1.0\ndef Xform \"a b\"\n{\n}\n",                         // name not an identifier
      "#usda 1.0\ndef Xform \"a\"\n{\n",                              // unterminated prim
      "#usda 1.0\ndef Xform \"a\"\n{\n    float3 x = (1, 2)\n}\n",    // wrong tuple size
      "#usda 1.0\ndef Xform \"a\"\n{\n    int x = 1.5\n}\n",          // not an integer
      "#usda 1.0\ndef Xform \"a\"\n{\n    flaot x = 1\n}\n",          // unknown type
      "#usda 1.0\ndef Xform \"a\"\n{\n    string s = \"a\\q\"\n}\n",  // bad escape
      "#usda 1.0\ndef Xform \"a\"\n{\n    string s = \"a\n\"\n}\n",   // newline in a string
      "#usda 1.0\ndef Xform \"a\"\n{\n    float[] f = [1, 2,, 3]\n}\n",
      "#usda 1.0\ndef Xform \"a\"\n{\n    float f.timeSamples = { 2: 1, 1: 2 }\n}\n",
      "#usda 1.0\ndef Xform \"a\"\n{\n    float f = 1\n    float f = 2\n}\n",
      "#usda 1.0\ndef Xform \"a\"\n{\n    float f = 1e\n}\n",
      "#usda 1.0\ndef Xform \"a\"\n{\n}\ndef Xform \"a\"\n{\n}\n}\n",
      "#usda 1.0\ndef Xform \"a\"\n{\n    string s = \"\xc3\x28\"\n}\n",  // not UTF-8
      "#usda 1.0\ndef Xform \"a\"\n{\n}\nover \"a\"\n{\n}\n",  // one path specified twice
  };
  for (const std::string& text : bad)
    EXPECT_THROW(test::usda::parse(text), test::usda::ParseError) << text;
}

// --- tokens -----------------------------------------------------------------------------------

TEST(UsdaText, NumbersRoundTripAndStringsEscape) {
  for (float v : {0.1f, 1.f / 3, 1e-30f, 123456.78f, -2.5e-7f, 16777216.f}) {
    std::string s;
    usda::append_number(s, v);
    EXPECT_EQ(std::strtof(s.c_str(), nullptr), v) << s;
  }
  std::string inf;
  usda::append_number(inf, -std::numeric_limits<float>::infinity());
  EXPECT_EQ(inf, "-inf");
  EXPECT_EQ(usda::quoted("a \"b\" \\ \n\x01 é"), "\"a \\\"b\\\" \\\\ \\n\\x01 é\"");
  usda::PrimNames names;
  EXPECT_EQ(names.unique("Hair"), "Hair");
  EXPECT_EQ(names.unique("Hair"), "Hair_2");
  EXPECT_EQ(names.unique("my hair (1)"), "my_hair_1_");
  EXPECT_EQ(names.unique("3rd"), "_3rd");
  EXPECT_EQ(names.unique(""), "_");
  EXPECT_EQ(names.unique("Çheveux"), "_heveux");
  EXPECT_TRUE(usda::is_identifier("_heveux"));
  EXPECT_FALSE(usda::is_identifier("3rd"));
}

// --- the layer --------------------------------------------------------------------------------

TEST(UsdExport, StrandsGuidesMeshesAndCamerasRoundTrip) {
  const Scene scene = make_scene();
  const fs::path path = out_path("scene.usda");
  const ExportSummary summary = write_usda(path, scene);
  EXPECT_EQ(summary.meshes, 1u);
  EXPECT_EQ(summary.strand_sets, 2u);
  EXPECT_EQ(summary.cameras, 2u);
  EXPECT_EQ(summary.triangles, 4u);
  EXPECT_EQ(summary.segments, 3u + 3u);
  const Layer l = parse_file(path);
  EXPECT_EQ(l.metadata.at("defaultPrim").text, "Scene");
  EXPECT_EQ(l.metadata.at("upAxis").text, "Y");
  EXPECT_EQ(l.metadata.at("metersPerUnit").number, 1.0);
  EXPECT_FALSE(l.metadata.count("startTimeCode"));
  ASSERT_EQ(l.prims.size(), 1u);

  const Prim* hair = l.find("/Scene/Hair");
  ASSERT_TRUE(hair);
  EXPECT_EQ(hair->type, "BasisCurves");
  EXPECT_EQ(studio_name(*hair), "Hair");
  EXPECT_EQ(hair->attribute("type")->value->text, "linear");
  EXPECT_TRUE(hair->attribute("type")->uniform);
  EXPECT_EQ(numbers(*hair->attribute("curveVertexCounts")->value), (std::vector<double>{3, 2}));
  const auto points = tuples(*hair->attribute("points")->value);
  const auto& source = *scene.find(node_named(scene, "Hair"))->as<StrandSetData>();
  ASSERT_EQ(points.size(), 5u);
  for (std::size_t i = 0; i < points.size(); ++i)
    EXPECT_EQ(points[i].cast<float>(),
              source.positions.row(static_cast<Eigen::Index>(i)).transpose());
  EXPECT_TRUE(world_matrix(l, "/Scene/Hair")
                  .isApprox(scene.world_matrix(node_named(scene, "Hair")).cast<double>()));

  // Widths: diameters, 80 µm at the root narrowing to a fifth at the tip.
  const Attribute* widths = hair->attribute("widths");
  EXPECT_EQ(interpolation(*widths), "vertex");
  const auto w = numbers(*widths->value);
  ASSERT_EQ(w.size(), 5u);
  EXPECT_FLOAT_EQ(static_cast<float>(w[0]), 80e-6f);
  EXPECT_GT(w[0], w[1]);
  EXPECT_GT(w[1], w[2]);
  EXPECT_FLOAT_EQ(static_cast<float>(w[2]), 16e-6f);
  EXPECT_FLOAT_EQ(static_cast<float>(w[4]), 16e-6f);
  const Attribute* colour = hair->attribute("primvars:displayColor");
  EXPECT_EQ(interpolation(*colour), "vertex");
  EXPECT_EQ(tuples(*colour->value).size(), 5u);
  EXPECT_EQ(numbers(*hair->attribute("primvars:groom_guide")->value), (std::vector<double>{0, 0}));
  EXPECT_EQ(interpolation(*hair->attribute("primvars:groom_id")), "uniform");
  EXPECT_EQ(numbers(*hair->attribute("primvars:groom_id")->value), (std::vector<double>{0, 1}));
  EXPECT_FALSE(hair->attribute("primvars:groom_root_uv"));
  const auto extent = tuples(*hair->attribute("extent")->value);
  EXPECT_NEAR(extent[0].y(), -0.2 - 40e-6, 1e-7);

  const Prim* guides = l.find("/Scene/Guides");
  ASSERT_TRUE(guides);
  EXPECT_EQ(numbers(*guides->attribute("primvars:groom_guide")->value),
            (std::vector<double>{1, 1}));
  EXPECT_EQ(interpolation(*guides->attribute("primvars:displayColor")), "uniform");

  const Prim* tetra = l.find("/Scene/Tetra");
  ASSERT_TRUE(tetra);
  EXPECT_EQ(tetra->type, "Mesh");
  EXPECT_EQ(tetra->attribute("orientation")->value->text, "rightHanded");
  EXPECT_EQ(numbers(*tetra->attribute("faceVertexCounts")->value), std::vector<double>(4, 3));
  EXPECT_EQ(numbers(*tetra->attribute("faceVertexIndices")->value).size(), 12u);
  EXPECT_EQ(tuples(*tetra->attribute("points")->value).size(), 4u);
  EXPECT_EQ(tuples(*tetra->attribute("normals")->value).size(), 4u);
  EXPECT_EQ(interpolation(*tetra->attribute("primvars:displayColor")), "constant");
  // Faces (0 2 1) and (0 1 3) have two scalp corners; (0 3 2) and (1 2 3) three different labels.
  ASSERT_TRUE(tetra->child("scalp"));
  ASSERT_TRUE(tetra->child("unlabelled"));
  EXPECT_FALSE(tetra->child("face"));
  EXPECT_EQ(tetra->child("scalp")->type, "GeomSubset");
  EXPECT_EQ(tetra->child("scalp")->attribute("elementType")->value->text, "face");
  EXPECT_EQ(tetra->child("scalp")->attribute("familyName")->value->text, "region");
  EXPECT_EQ(numbers(*tetra->child("scalp")->attribute("indices")->value),
            (std::vector<double>{0, 1}));
  EXPECT_EQ(numbers(*tetra->child("unlabelled")->attribute("indices")->value),
            (std::vector<double>{2, 3}));

  const Prim* front = l.find("/Scene/Cameras/front");
  ASSERT_TRUE(front);
  EXPECT_EQ(front->type, "Camera");
  EXPECT_FLOAT_EQ(static_cast<float>(front->attribute("focalLength")->value->number),
                  500.f * 36 / 640);
  EXPECT_FLOAT_EQ(static_cast<float>(front->attribute("horizontalAperture")->value->number), 36.f);
  EXPECT_FLOAT_EQ(static_cast<float>(front->attribute("verticalAperture")->value->number), 27.f);
  EXPECT_EQ(front->attribute("horizontalApertureOffset")->value->number, 0.0);
  const Prim* shifted = l.find("/Scene/Cameras/shifted");
  EXPECT_FLOAT_EQ(static_cast<float>(shifted->attribute("horizontalApertureOffset")->value->number),
                  -10.f * 36 / 640);
  // The camera at (0, 0, 2) looks down -z with y up: USD's own camera frame, unrotated.
  const Eigen::Matrix4d cam = world_matrix(l, "/Scene/Cameras/front");
  const Eigen::Matrix3d rotation = cam.topLeftCorner<3, 3>();
  EXPECT_TRUE(rotation.isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  const Eigen::Vector3d position = cam.topRightCorner<3, 1>();
  EXPECT_TRUE(position.isApprox(Eigen::Vector3d(0, 0, 2)));
  EXPECT_EQ(numbers(*front->attribute("clippingRange")->value).size(), 2u);
}

TEST(UsdExport, PresetsWriteTheirAxesAndUnits) {
  const Scene scene = make_scene();
  // Root of the second strand: (0.1, 0, 0) in the set, 1 m up in the studio: (0.1, 1, 0).
  struct Case {
    std::string preset;
    Eigen::Vector3d expected;
    double metres_per_unit;
  };
  for (const Case& c : {Case{"blender", {0.1, 0, 1}, 1.0}, Case{"unreal", {10, 0, 100}, 0.01},
                        Case{"maya", {10, 100, 0}, 0.01}}) {
    const fs::path path = out_path(c.preset + ".usda");
    write_usda(path, scene, preset(c.preset));
    const Layer l = parse_file(path);
    EXPECT_EQ(l.metadata.at("upAxis").text, c.preset == "maya" ? "Y" : "Z");
    EXPECT_EQ(l.metadata.at("metersPerUnit").number, c.metres_per_unit);
    EXPECT_NE(read_text(path).find("string preset = \"" + c.preset + "\""), std::string::npos);
    const auto points = tuples(*l.find("/Scene/Hair")->attribute("points")->value);
    const Eigen::Vector3d root = apply(world_matrix(l, "/Scene/Hair"), points[3]);
    EXPECT_TRUE(root.isApprox(c.expected, 1e-6)) << c.preset << ": " << root.transpose();
    // Widths are in file units.
    const auto w = numbers(*l.find("/Scene/Hair")->attribute("widths")->value);
    EXPECT_NEAR(w[0], 80e-6 / c.metres_per_unit, 1e-9 / c.metres_per_unit);
    // Cameras stay rigid and in file units: the centre (0, 0, 2) moves, the frame only turns.
    const Eigen::Matrix4d cam = world_matrix(l, "/Scene/Cameras/front");
    const Eigen::Matrix3d r = cam.topLeftCorner<3, 3>();
    EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-9)) << c.preset;
    const Eigen::Vector3d centre = c.preset == "maya"
                                       ? Eigen::Vector3d(0, 0, 200)
                                       : Eigen::Vector3d(0, -2, 0) / c.metres_per_unit;
    const Eigen::Vector3d position = cam.topRightCorner<3, 1>();
    EXPECT_TRUE(position.isApprox(centre, 1e-9)) << c.preset;
    const auto clip = numbers(*l.find("/Scene/Cameras/front")->attribute("clippingRange")->value);
    EXPECT_FLOAT_EQ(static_cast<float>(clip[0]), static_cast<float>(0.01 / c.metres_per_unit));
  }
}

TEST(UsdExport, NamesBecomeUniqueIdentifiersAndKeepTheStudioName) {
  Scene scene;
  const std::vector<std::string> names = {"my hair", "Çheveux", "3rd \"quoted\" \\ name\n\x01",
                                          "Hair", "Hair"};
  for (const std::string& name : names)
    scene.add(name, std::shared_ptr<const StrandSetData>(std::make_shared<StrandSetData>(
                        StrandSetData::from_polylines({{{0, 0, 0}, {0, 1, 0}}}))));
  const fs::path path = out_path("names.usda");
  write_usda(path, scene);
  const Layer l = parse_file(path);
  const Prim& root = l.prims.at(0);
  ASSERT_EQ(root.children.size(), names.size());
  const std::vector<std::string> expected = {"my_hair", "_heveux", "_3rd_quoted_name_", "Hair",
                                             "Hair_2"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    EXPECT_EQ(root.children[i].name, expected[i]);
    EXPECT_TRUE(usda::is_identifier(root.children[i].name));
    EXPECT_EQ(studio_name(root.children[i]), names[i]);
  }
}

TEST(UsdExport, EmptyAndOnePointStrands) {
  Scene scene;
  auto some = std::make_shared<StrandSetData>(StrandSetData::from_polylines(
      {{{0, 0, 0}}, {{0, 0, 0}, {0, 1, 0}}, {{1, 0, 0}}, {{2, 0, 0}, {2, 1, 0}, {2, 2, 0}}}));
  scene.add("Some", std::shared_ptr<const StrandSetData>(some));
  scene.add("Empty", std::shared_ptr<const StrandSetData>(std::make_shared<StrandSetData>()));
  const fs::path path = out_path("one_point.usda");
  const ExportSummary summary = write_usda(path, scene);
  EXPECT_EQ(summary.strand_sets, 1u);
  ASSERT_EQ(summary.notes.size(), 2u);
  auto noted = [&](const std::string& text) {
    return std::any_of(summary.notes.begin(), summary.notes.end(),
                       [&](const std::string& n) { return n.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(noted("Some: 2 strands with fewer than 2 points"));
  EXPECT_TRUE(noted("Empty: not written"));
  const Layer l = parse_file(path);
  const Prim* s = l.find("/Scene/Some");
  ASSERT_TRUE(s);
  EXPECT_FALSE(l.find("/Scene/Empty"));
  EXPECT_EQ(numbers(*s->attribute("curveVertexCounts")->value), (std::vector<double>{2, 3}));
  // groom_id keeps the strands' indices in the set.
  EXPECT_EQ(numbers(*s->attribute("primvars:groom_id")->value), (std::vector<double>{1, 3}));
  EXPECT_EQ(tuples(*s->attribute("points")->value).size(), 5u);

  Scene empty;
  empty.add("Empty", std::shared_ptr<const StrandSetData>(std::make_shared<StrandSetData>()));
  const fs::path nothing = out_path("nothing.usda");
  try {
    write_usda(nothing, empty);
    FAIL() << "expected a FileError";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing to export"), std::string::npos);
  }
  EXPECT_FALSE(fs::exists(nothing));
  SceneExportOptions no_kinds;
  no_kinds.meshes = no_kinds.strands = no_kinds.guides = no_kinds.cameras = false;
  EXPECT_THROW(write_usda(nothing, make_scene(), no_kinds), FileError);
}

TEST(UsdExport, KindFiltersAndExtension) {
  SceneExportOptions o;
  o.meshes = false;
  o.cameras = false;
  const fs::path path = out_path("filtered.usda");
  write_usda(path, make_scene(), o);
  const Layer l = parse_file(path);
  EXPECT_FALSE(l.find("/Scene/Tetra"));
  EXPECT_FALSE(l.find("/Scene/Cameras"));
  EXPECT_TRUE(l.find("/Scene/Hair"));
  EXPECT_THROW(write_usda(out_path("scene.usd"), make_scene()), FileError);
}

TEST(UsdExport, AtomicWriteLeavesNothingOnFailure) {
  const fs::path dir = test::fresh_output_dir("usd_export", "atomic");
  { std::ofstream(dir / "file") << "x"; }
  EXPECT_THROW(write_usda(dir / "file" / "scene.usda", make_scene()), FileError);
  fs::create_directory(dir / "taken.usda");  // a directory where the file should go
  EXPECT_THROW(write_usda(dir / "taken.usda", make_scene()), FileError);
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"file", "taken.usda"}));
  write_usda(dir / "scene.usda", make_scene());
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"file", "scene.usda", "taken.usda"}));
}

// --- animation ----------------------------------------------------------------------------------

TEST(UsdExport, BakedAnimationAsTimeSamples) {
  const Scene scene = make_scene();
  const BakedAnimation a = make_animation(scene, 3);
  const fs::path path = out_path("animated.usda");
  const ExportSummary summary = write_usda(path, scene, preset("blender"), &a);
  EXPECT_EQ(summary.animated_frames, 3u);
  const Layer l = parse_file(path);
  EXPECT_EQ(l.metadata.at("startTimeCode").number, 0);
  EXPECT_EQ(l.metadata.at("endTimeCode").number, 2);
  EXPECT_EQ(l.metadata.at("timeCodesPerSecond").number, 24);
  EXPECT_EQ(l.metadata.at("framesPerSecond").number, 24);

  // The rest hair is replaced by the frames; the mesh moves under the head.
  const Prim* hair = l.find("/Scene/Hair");
  ASSERT_TRUE(hair);
  const Attribute* points = hair->attribute("points");
  ASSERT_TRUE(points && points->time_sampled);
  ASSERT_EQ(points->samples.size(), 3u);
  EXPECT_FALSE(points->value);
  EXPECT_EQ(hair->attribute("extent")->samples.size(), 3u);
  for (int f = 0; f < 3; ++f) {
    const auto p = tuples(points->samples[static_cast<std::size_t>(f)].second);
    ASSERT_EQ(p.size(), 5u);
    const Eigen::Vector3f world =
        a.strand_frames[static_cast<std::size_t>(f)]->positions.row(4).transpose();
    EXPECT_TRUE(p[4].isApprox(Eigen::Vector3d(world.x(), -world.z(), world.y()), 1e-6));
  }
  EXPECT_FALSE(l.find("/Scene/Tetra"));
  const Prim* head = l.find("/Scene/Head_motion");
  ASSERT_TRUE(head);
  EXPECT_EQ(studio_name(*head), "Head motion");
  ASSERT_TRUE(head->child("Tetra"));
  const Attribute* pose = head->attribute("xformOp:transform");
  ASSERT_EQ(pose->samples.size(), 3u);
  // Frame 2 in file axes: a vertex of the tetrahedron (1, 0, 0) goes to pose * world.
  const Eigen::Matrix4d head2 = matrix(pose->samples[2].second);
  const Eigen::Vector3d moved = apply(head2 * local_matrix(*head->child("Tetra")),
                                      tuples(*head->child("Tetra")->attribute("points")->value)[1]);
  const Eigen::Vector3f studio = a.rotations[2] * Eigen::Vector3f(1, 0, 0) + a.translations[2];
  EXPECT_TRUE(moved.isApprox(Eigen::Vector3d(studio.x(), -studio.z(), studio.y()), 1e-6));
}

TEST(UsdExport, InconsistentAnimationIsRejected) {
  const Scene scene = make_scene();
  const fs::path path = out_path("bad_animation.usda");
  BakedAnimation a = make_animation(scene, 3);
  a.translations.pop_back();
  EXPECT_THROW(write_usda(path, scene, {}, &a), std::invalid_argument);
  a = make_animation(scene, 3);
  auto other = std::make_shared<StrandSetData>(*a.strand_frames[1]);
  other->offsets = {0, 5};
  a.strand_frames[1] = other;
  EXPECT_THROW(write_usda(path, scene, {}, &a), std::invalid_argument);
  a = make_animation(scene, 3);
  a.rotations[2].coeffs().setConstant(NAN);
  EXPECT_THROW(write_usda(path, scene, {}, &a), std::invalid_argument);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(listing(path.parent_path()).size(), 0u);
}

// The layout as a streaming caller has it: offsets and colours, no positions.
AnimationFileLayout layout_of(const BakedAnimation& a) {
  AnimationFileLayout layout = animation_layout(a);
  auto strands = std::make_shared<StrandSetData>(*a.strand_frames[0]);
  strands->positions.resize(0, 3);  // the layout's positions are not used
  layout.strands = strands;
  return layout;
}

anim::RigidPose pose_of(const BakedAnimation& a, std::size_t f) {
  anim::RigidPose p;
  p.rotation = a.rotations[f];
  p.translation = a.translations[f];
  return p;
}

TEST(UsdExport, StreamingWriterGivesTheSameLayer) {
  const Scene scene = make_scene();
  const BakedAnimation a = make_animation(scene, 4);
  const fs::path whole = out_path("whole.usda"), streamed = out_path("streamed.usda");
  for (const std::string p : {"studio", "unreal"}) {
    write_usda(whole, scene, preset(p), &a);
    fs::remove(streamed);
    auto writer = open_usda_animation(streamed, scene, preset(p), layout_of(a));
    for (std::size_t f = 0; f < 4; ++f) {
      writer->write_frame(pose_of(a, f), *a.strand_frames[f]);
      EXPECT_FALSE(fs::exists(streamed));
    }
    const ExportSummary summary = writer->finish();
    EXPECT_EQ(summary.animated_frames, 4u);
    EXPECT_EQ(read_text(streamed), read_text(whole)) << p;
  }
  EXPECT_EQ(listing(whole.parent_path()),
            (std::vector<std::string>{"streamed.usda", "whole.usda"}));
}

TEST(UsdExport, StreamingWriterLeavesNothingUnlessFinished) {
  const Scene scene = make_scene();
  const BakedAnimation a = make_animation(scene, 3);
  const fs::path dir = test::fresh_output_dir("usd_export", "unfinished");
  {
    auto writer = open_usda_animation(dir / "a.usda", scene, {}, layout_of(a));
    writer->write_frame(pose_of(a, 0), *a.strand_frames[0]);
    EXPECT_EQ(listing(dir).size(), 1u);  // the temporary
  }
  EXPECT_TRUE(listing(dir).empty());
  {
    auto writer = open_usda_animation(dir / "a.usda", scene, {}, layout_of(a));
    writer->write_frame(pose_of(a, 0), *a.strand_frames[0]);
    EXPECT_THROW(writer->finish(), std::invalid_argument);  // two frames missing
    StrandSetData wrong = *a.strand_frames[1];
    wrong.positions(0, 0) = NAN;
    EXPECT_THROW(writer->write_frame(pose_of(a, 1), wrong), std::invalid_argument);
  }
  EXPECT_TRUE(listing(dir).empty());
  AnimationFileLayout no_frames = layout_of(a);
  no_frames.frames = 0;
  EXPECT_THROW(open_usda_animation(dir / "a.usda", scene, {}, no_frames), std::invalid_argument);
  EXPECT_THROW(open_usda_animation(dir / "missing" / "a.usda", scene, {}, layout_of(a)), FileError);
  EXPECT_TRUE(listing(dir).empty());
}

// Layers for the independent reader (tests/readers/usd_tinyusdz_check.mjs), written with the
// studio and Blender presets to $SS_USD_READER_DIR when it is set.
TEST(UsdReaderSamples, WriteLayers) {
  const char* dir = std::getenv("SS_USD_READER_DIR");
  if (!dir) GTEST_SKIP() << "SS_USD_READER_DIR not set";
  const Scene scene = make_scene();
  fs::create_directories(dir);
  write_usda(fs::path(dir) / "scene.usda", scene);
  write_usda(fs::path(dir) / "scene_blender.usda", scene, preset("blender"));
  const BakedAnimation a = make_animation(scene, 3);
  write_usda(fs::path(dir) / "animated.usda", scene, {}, &a);
}

}  // namespace
}  // namespace ss
