// Tests of pose track files: JSON and CSV round trips, matrices and quaternions repaired with a
// warning, NaN and other bad input reported with file and line or frame, and glTF node
// animations (LINEAR, STEP, CUBICSPLINE, parents, node by name) through tinygltf.
#include "core/anim/pose_track_io.hpp"

#include "core/anim/motion_presets.hpp"
#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

namespace ss::anim {
namespace {

namespace fs = std::filesystem;

fs::path dir() {
  return test::output_dir("pose_track_io");
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  write_file_atomic(p, text);
  return p;
}

// The FileError message of reading `path`, or "" when it reads.
std::string read_error(const fs::path& path, const PoseTrackReadOptions& o = {}) {
  try {
    read_pose_track(path, o);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

PoseTrackData sample_track() {
  MotionPresetParams p = motion_preset_params(MotionPreset::Walk);
  p.frames = 17;
  p.frames_per_second = 24;
  return make_motion_track(p);
}

TEST(PoseTrackIo, JsonAndCsvRoundTripExactly) {
  const PoseTrackData track = sample_track();
  for (const char* name : {"walk.json", "walk.csv"}) {
    const fs::path p = dir() / name;
    write_pose_track(p, track);
    const PoseTrackFile back = read_pose_track(p);
    EXPECT_TRUE(back.warnings.empty()) << back.warnings.front();
    EXPECT_EQ(back.track.frames_per_second, 24.0);
    ASSERT_EQ(back.track.frame_count(), track.frame_count());
    for (std::size_t f = 0; f < track.frame_count(); ++f) {
      EXPECT_EQ(back.track.translations[f], track.translations[f]) << name << " frame " << f;
      EXPECT_EQ(back.track.rotations[f].coeffs(), track.rotations[f].coeffs()) << name;
    }
  }
}

TEST(PoseTrackIo, JsonAcceptsMatricesAndRepairsThemWithAWarning) {
  // Frame 0: an exact rotation about y by 90 degrees; frame 1: the same scaled by 1.1 (not a
  // rotation); frame 2: a quaternion of norm 2.
  const fs::path p = write("matrices.json", R"({"fps": 10, "frames": [
      {"matrix": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], "translation": [1, 2, 3]},
      {"matrix": [0, 0, 1.1, 0, 1.1, 0, -1.1, 0, 0]},
      {"rotation": [2, 0, 0, 0]}]})");
  const PoseTrackFile f = read_pose_track(p);
  ASSERT_EQ(f.track.frame_count(), 3u);
  EXPECT_EQ(f.track.frames_per_second, 10.0);
  const Eigen::Quaternionf expected(
      Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitY()));
  EXPECT_LT(f.track.rotations[0].angularDistance(expected), 1e-6f);
  EXPECT_LT(f.track.rotations[1].angularDistance(expected), 1e-6f);
  EXPECT_EQ(f.track.translations[0], Eigen::Vector3f(1, 2, 3));
  EXPECT_EQ(f.track.translations[1], Eigen::Vector3f::Zero());
  EXPECT_NEAR(f.track.rotations[2].w(), 1.0f, 1e-7f);
  ASSERT_EQ(f.warnings.size(), 2u);
  EXPECT_TRUE(contains(f.warnings[0], "non-unit quaternions")) << f.warnings[0];
  EXPECT_TRUE(contains(f.warnings[0], "frame 2")) << f.warnings[0];
  EXPECT_TRUE(contains(f.warnings[1], "nearest rotation")) << f.warnings[1];
  EXPECT_TRUE(contains(f.warnings[1], "frame 1")) << f.warnings[1];
  EXPECT_TRUE(contains(f.warnings[1], p.string())) << f.warnings[1];
}

TEST(PoseTrackIo, NearestRotationRefusesReflectionsAndSingularMatrices) {
  double dev = 0;
  const Eigen::Matrix3d m =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Quaternionf q = nearest_rotation(1.0 * m, &dev);
  EXPECT_LT(dev, 1e-12);
  EXPECT_LT((q.toRotationMatrix().cast<double>() - m).cwiseAbs().maxCoeff(), 1e-6);
  // A shear is replaced by its polar factor.
  Eigen::Matrix3d shear = m;
  shear(0, 1) += 0.05;
  nearest_rotation(shear, &dev);
  EXPECT_GT(dev, 1e-3);
  EXPECT_THROW(nearest_rotation(-m), std::invalid_argument);
  EXPECT_THROW(nearest_rotation(Eigen::Matrix3d::Zero()), std::invalid_argument);
  Eigen::Matrix3d nan = m;
  nan(1, 1) = std::nan("");
  EXPECT_THROW(nearest_rotation(nan), std::invalid_argument);
}

TEST(PoseTrackIo, CsvWithMatricesTimesAndUnknownColumns) {
  const fs::path p = write("times.csv",
                           "# a comment\n"
                           "time,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz,note\n"
                           "0.0,1,0,0,0,1,0,0,0,1,0,0,0,a\n"
                           "0.5,1,0,0,0,1,0,0,0,1,0,0.1,0,b\r\n"
                           "1.0,1,0,0,0,1,0,0,0,1.00004,0,0.2,0,c\n");
  const PoseTrackFile f = read_pose_track(p);
  EXPECT_EQ(f.track.frames_per_second, 2.0);
  ASSERT_EQ(f.track.frame_count(), 3u);
  EXPECT_FLOAT_EQ(f.track.translations[2].y(), 0.2f);
  ASSERT_EQ(f.warnings.size(), 1u);  // 1.00004 is within the tolerance; 'note' is no column
  EXPECT_TRUE(contains(f.warnings[0], "unknown columns ignored: 'note'")) << f.warnings[0];
  // The same without a frame rate anywhere: 30 with a warning.
  const fs::path q = write("nofps.csv", "qw,qx,qy,qz\n1,0,0,0\n1,0,0,0\n");
  const PoseTrackFile g = read_pose_track(q);
  EXPECT_EQ(g.track.frames_per_second, 30.0);
  EXPECT_EQ(g.track.translations[1], Eigen::Vector3f::Zero());
  ASSERT_EQ(g.warnings.size(), 1u);
  EXPECT_TRUE(contains(g.warnings[0], "30 assumed"));
  // The caller's frame rate wins.
  PoseTrackReadOptions o;
  o.frames_per_second = 60;
  EXPECT_EQ(read_pose_track(q, o).track.frames_per_second, 60.0);
}

TEST(PoseTrackIo, CsvWithLoneCarriageReturns) {
  const PoseTrackFile f = read_pose_track(write("cr.csv",
                                                "# fps: 10\rqw,qx,qy,qz,tx,ty,tz\r1,0,0,0,0,0,0\r"
                                                "1,0,0,0,0,0.5,0\r1,0,0,0,0,1,0"));
  EXPECT_EQ(f.track.frames_per_second, 10.0);
  ASSERT_EQ(f.track.frame_count(), 3u);
  EXPECT_FLOAT_EQ(f.track.translations[2].y(), 1.0f);
  const std::string e = read_error(write("cr_bad.csv", "qw,qx,qy,qz\r1,0,0,0\r1,0,x,0\r"));
  EXPECT_TRUE(contains(e, "cr_bad.csv:3:")) << e;
}

TEST(PoseTrackIo, BadCsvNamesTheFileAndLine) {
  const std::string header = "# frames_per_second: 30\nframe,qw,qx,qy,qz,tx,ty,tz\n";
  const auto err = [&](const std::string& name, const std::string& body) {
    return read_error(write(name, header + body));
  };
  std::string e = err("nan.csv", "0,1,0,0,0,0,0,0\n1,1,0,nan,0,0,0,0\n");
  EXPECT_TRUE(contains(e, "nan.csv:4: column qy is NaN")) << e;
  e = err("inf.csv", "0,1,0,0,0,0,inf,0\n");
  EXPECT_TRUE(contains(e, "inf.csv:3: column ty is not finite")) << e;
  e = err("text.csv", "0,1,0,0,0,0,zero,0\n");
  EXPECT_TRUE(contains(e, "text.csv:3: column ty: 'zero' is not a number")) << e;
  e = err("tiny.csv", "0,1,0,0,0,0,1e-400,0\n");
  EXPECT_TRUE(contains(e, "tiny.csv:3: column ty: '1e-400' is out of range")) << e;
  e = err("short.csv", "0,1,0,0,0,0,0\n");
  EXPECT_TRUE(contains(e, "short.csv:3: 7 fields, the header has 8")) << e;
  e = err("zero.csv", "0,0,0,0,0,0,0,0\n");
  EXPECT_TRUE(contains(e, "zero.csv:3: rotation is a zero quaternion")) << e;
  e = err("order.csv", "0,1,0,0,0,0,0,0\n2,1,0,0,0,0,0,0\n");
  EXPECT_TRUE(contains(e, "order.csv:4: frame 2 where frame 1 was expected")) << e;
  e = err("empty.csv", "");
  EXPECT_TRUE(contains(e, "empty.csv: the track has no frames")) << e;
  e = read_error(write("noheader.csv", "# only a comment\n"));
  EXPECT_TRUE(contains(e, "no header line")) << e;
  e = read_error(write("badheader.csv", "frame,qw,qx,qy,tx,ty,tz\n0,1,0,0,0,0,0\n"));
  EXPECT_TRUE(contains(e, "badheader.csv:1: the header needs")) << e;
  e = read_error(write("reflect.csv", "r00,r01,r02,r10,r11,r12,r20,r21,r22\n-1,0,0,0,1,0,0,0,1\n"));
  EXPECT_TRUE(contains(e, "reflect.csv:2: rotation matrix is a reflection")) << e;
  e = read_error(write("badfps.csv", "# fps: -3\nqw,qx,qy,qz\n1,0,0,0\n"));
  EXPECT_TRUE(contains(e, "badfps.csv:1: frames_per_second is not a positive number")) << e;
  e = read_error(write("uneven.csv", "time,qw,qx,qy,qz\n0,1,0,0,0\n0.1,1,0,0,0\n0.3,1,0,0,0\n"));
  EXPECT_TRUE(contains(e, "uneven.csv:3: time 0.1 s is off the uniform 6.66667 fps")) << e;
}

TEST(PoseTrackIo, BadJsonNamesTheFileAndLineOrFrame) {
  std::string e = read_error(write("broken.json",
                                   "{\n \"fps\": 30,\n \"frames\": [\n  {\"rotation\": [1, 0, 0, "
                                   "0]},\n  {\"rotation\": [NaN, 0, 0, 0]}\n ]\n}\n"));
  EXPECT_TRUE(contains(e, "broken.json:5: not valid JSON")) << e;
  e = read_error(write(
      "null.json",
      R"({"fps": 30, "frames": [{"rotation": [1, 0, 0, 0]}, {"rotation": [1, null, 0, 0]}]})"));
  EXPECT_TRUE(contains(e, "null.json: frame 1: rotation[1] is not a number (null)")) << e;
  e = read_error(write(
      "inf.json",
      R"({"fps": 30, "frames": [{"rotation": [1, 0, 0, 0], "translation": [0, 1e999, 0]}]})"));
  EXPECT_TRUE(contains(e, "inf.json: a number is out of range ('1e999')")) << e;
  EXPECT_FALSE(contains(e, "json.exception")) << e;
  e = read_error(write("norot.json", R"({"fps": 30, "frames": [{"translation": [0, 0, 0]}]})"));
  EXPECT_TRUE(contains(e, "frame 0: no \"rotation\"")) << e;
  e = read_error(write("noframes.json", R"({"fps": 30})"));
  EXPECT_TRUE(contains(e, "no \"frames\" array")) << e;
  e = read_error(write("badfps.json", R"({"fps": 0, "frames": [{"rotation": [1, 0, 0, 0]}]})"));
  EXPECT_TRUE(contains(e, "frames_per_second must be finite and positive")) << e;
  e = read_error(write("flip.json", R"({"frames": [{"matrix": [[1,0,0],[0,1,0],[0,0,-1]]}]})"));
  EXPECT_TRUE(contains(e, "frame 0: rotation matrix is a reflection")) << e;
  e = read_error(dir() / "missing.json");
  EXPECT_TRUE(contains(e, "missing.json")) << e;
  e = read_error(write("track.txt", "x"));
  EXPECT_TRUE(contains(e, "unknown pose track extension")) << e;
  EXPECT_THROW(write_pose_track(dir() / "out.txt", sample_track()), FileError);
  PoseTrackData bad = sample_track();
  bad.translations[3].x() = std::nanf("");
  try {
    write_pose_track(dir() / "bad.json", bad);
    ADD_FAILURE() << "a NaN track was written";
  } catch (const FileError& err) {
    EXPECT_TRUE(contains(err.what(), "frame 3: translation is not finite")) << err.what();
  }
}

TEST(PoseTrackIo, RepairNormalisesAndReports) {
  PoseTrackData t = sample_track();
  t.rotations[4].coeffs() *= 3.0f;
  const auto w = repair_pose_track(t, "mine");
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(contains(w[0], "mine: 1 frame had non-unit quaternions")) << w[0];
  EXPECT_NEAR(t.rotations[4].norm(), 1.0f, 1e-6f);
  t.rotations[2].coeffs().setZero();
  EXPECT_THROW(repair_pose_track(t, "mine"), std::invalid_argument);
  PoseTrackData u = sample_track();
  u.translations.pop_back();
  EXPECT_THROW(repair_pose_track(u, "mine"), std::invalid_argument);
}

// ---- glTF ----

int add_floats(tinygltf::Model& m, const std::vector<float>& v, int type, std::size_t count) {
  tinygltf::Buffer& b = m.buffers[0];
  const std::size_t offset = b.data.size();
  b.data.resize(offset + v.size() * 4);
  std::memcpy(b.data.data() + offset, v.data(), v.size() * 4);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = offset;
  view.byteLength = v.size() * 4;
  m.bufferViews.push_back(view);
  tinygltf::Accessor a;
  a.bufferView = static_cast<int>(m.bufferViews.size() - 1);
  a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a.type = type;
  a.count = count;
  if (type == TINYGLTF_TYPE_SCALAR) {
    a.minValues = {v.front()};
    a.maxValues = {v.back()};
  }
  m.accessors.push_back(a);
  return static_cast<int>(m.accessors.size() - 1);
}

// A head node under a translated parent, rotating 0 -> 90 degrees about y over 1 s and moving
// up 0.1 m; `interpolation` for both channels.
tinygltf::Model head_model(const std::string& interpolation) {
  tinygltf::Model m;
  m.buffers.emplace_back();
  tinygltf::Node parent;
  parent.name = "Body";
  parent.translation = {0, 1, 0};
  parent.children = {1};
  tinygltf::Node head;
  head.name = "Head";
  m.nodes = {parent, head};
  tinygltf::Scene scene;
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  const float s = std::sin(static_cast<float>(M_PI / 4)),
              c = std::cos(static_cast<float>(M_PI / 4));
  const bool cubic = interpolation == "CUBICSPLINE";
  const int times = add_floats(m, {0.0f, 1.0f}, TINYGLTF_TYPE_SCALAR, 2);
  std::vector<float> rot = {0, 0, 0, 1, 0, s, 0, c};
  std::vector<float> tr = {0, 0, 0, 0, 0.1f, 0};
  if (cubic) {  // zero tangents around each key
    rot = {0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, s, 0, c, 0, 0, 0, 0};
    tr = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0.1f, 0, 0, 0, 0};
  }
  const int rot_out = add_floats(m, rot, TINYGLTF_TYPE_VEC4, cubic ? 6 : 2);
  const int tr_out = add_floats(m, tr, TINYGLTF_TYPE_VEC3, cubic ? 6 : 2);
  tinygltf::Animation anim;
  anim.name = "nod";
  tinygltf::AnimationSampler rs, ts;
  rs.input = ts.input = times;
  rs.output = rot_out;
  ts.output = tr_out;
  rs.interpolation = ts.interpolation = interpolation;
  anim.samplers = {rs, ts};
  tinygltf::AnimationChannel rc, tc;
  rc.sampler = 0;
  rc.target_node = 1;
  rc.target_path = "rotation";
  tc.sampler = 1;
  tc.target_node = 1;
  tc.target_path = "translation";
  anim.channels = {rc, tc};
  m.animations.push_back(anim);
  return m;
}

fs::path write_gltf(const tinygltf::Model& m, const std::string& name) {
  std::ostringstream out;
  tinygltf::TinyGLTF w;
  const bool binary = name.size() > 4 && name.substr(name.size() - 4) == ".glb";
  EXPECT_TRUE(w.WriteGltfSceneToStream(&m, out, !binary, binary));
  const fs::path p = dir() / name;
  write_file_atomic(p, out.str());
  return p;
}

TEST(PoseTrackIo, GltfLinearIsSampledAtTheFrameRate) {
  for (const char* name : {"linear.gltf", "linear.glb"}) {
    const fs::path p = write_gltf(head_model("LINEAR"), name);
    PoseTrackReadOptions o;
    o.frames_per_second = 4;
    const PoseTrackFile f = read_pose_track(p, o);
    EXPECT_TRUE(f.warnings.empty());
    EXPECT_EQ(f.track.frames_per_second, 4.0);
    ASSERT_EQ(f.track.frame_count(), 5u) << name;  // 0, 0.25, ..., 1 s
    for (std::size_t k = 0; k < 5; ++k) {
      const float u = static_cast<float>(k) / 4;
      const Eigen::Quaternionf want(
          Eigen::AngleAxisf(u * static_cast<float>(M_PI / 2), Eigen::Vector3f::UnitY()));
      EXPECT_LT(f.track.rotations[k].angularDistance(want), 1e-5f) << k;
      // The parent's translation comes first.
      EXPECT_NEAR(f.track.translations[k].y(), 1.0f + 0.1f * u, 1e-6f) << k;
    }
  }
}

TEST(PoseTrackIo, GltfStepAndCubicSpline) {
  PoseTrackReadOptions o;
  o.frames_per_second = 4;
  const PoseTrackFile step = read_pose_track(write_gltf(head_model("STEP"), "step.gltf"), o);
  ASSERT_EQ(step.track.frame_count(), 5u);
  for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(step.track.translations[k].y(), 1.0f, 1e-6f);
  EXPECT_NEAR(step.track.translations[4].y(), 1.1f, 1e-6f);
  const PoseTrackFile cubic =
      read_pose_track(write_gltf(head_model("CUBICSPLINE"), "cubic.gltf"), o);
  ASSERT_EQ(cubic.track.frame_count(), 5u);
  // Zero tangents: Hermite smoothstep 3u^2 - 2u^3, 0.5 at the middle.
  EXPECT_NEAR(cubic.track.translations[2].y(), 1.05f, 1e-6f);
  EXPECT_NEAR(cubic.track.translations[1].y(), 1.0f + 0.1f * (3 * 0.0625f - 2 * 0.015625f), 1e-6f);
  EXPECT_NEAR(cubic.track.rotations[4].norm(), 1.0f, 1e-6f);
}

// Two keys 100 hours apart would be sampled into ten million frames: refused at once.
TEST(PoseTrackIo, GltfKeysFarApartAreTooManyFrames) {
  tinygltf::Model m = head_model("LINEAR");
  const float late = 360000.0f;  // the second key, in seconds
  std::memcpy(m.buffers[0].data.data() + 4, &late, 4);
  m.accessors[0].maxValues = {late};
  const std::string e = read_error(write_gltf(m, "far.gltf"));
  EXPECT_TRUE(contains(e, "far.gltf: animation 0 'nod': 360000 s at 30 fps is too many frames"))
      << e;
}

// Found by the fuzz target: a node whose parents form a cycle was followed for ever.
TEST(PoseTrackIo, GltfParentCycleIsAnError) {
  tinygltf::Model m = head_model("LINEAR");
  m.nodes[1].children = {0};  // Body -> Head -> Body
  const std::string e = read_error(write_gltf(m, "cycle.gltf"));
  EXPECT_TRUE(contains(e, "cycle.gltf: the parents of node 1 form a cycle")) << e;
}

TEST(PoseTrackIo, GltfNodeByNameAndBadFiles) {
  tinygltf::Model m = head_model("LINEAR");
  PoseTrackReadOptions o;
  o.gltf_node = "Head";
  EXPECT_EQ(read_pose_track(write_gltf(m, "named.gltf"), o).track.frame_count(), 31u);  // 30 fps
  o.gltf_node = "Tail";
  std::string e = read_error(dir() / "named.gltf", o);
  EXPECT_TRUE(contains(e, "no node named 'Tail'")) << e;
  o.gltf_node = "Body";
  e = read_error(dir() / "named.gltf", o);
  EXPECT_TRUE(contains(e, "neither rotates nor translates node 0 'Body'")) << e;
  o = {};
  o.gltf_animation = 3;
  e = read_error(dir() / "named.gltf", o);
  EXPECT_TRUE(contains(e, "animation 3 does not exist")) << e;
  // A NaN key.
  tinygltf::Model nan = head_model("LINEAR");
  const float bad = std::nanf("");
  std::memcpy(nan.buffers[0].data.data() + 8 + 16 + 4, &bad, 4);  // rotation key 1, y
  e = read_error(write_gltf(nan, "nan.gltf"));
  EXPECT_TRUE(contains(
      e, "nan.gltf: animation 0 'nod' channel 0 (rotation): key 1 (t = 1 s) is not finite"))
      << e;
  // An accessor that reaches past its buffer.
  tinygltf::Model big = head_model("LINEAR");
  big.accessors[1].count = 50;
  e = read_error(write_gltf(big, "big.gltf"));
  EXPECT_TRUE(contains(e, "reaches beyond its buffer")) << e;
  // No animation at all, and not glTF at all.
  tinygltf::Model none = head_model("LINEAR");
  none.animations.clear();
  e = read_error(write_gltf(none, "none.gltf"));
  EXPECT_TRUE(contains(e, "the file has no animations")) << e;
  e = read_error(write("junk.glb", "glTF but not really"));
  EXPECT_TRUE(contains(e, "junk.glb: not a loadable glTF file")) << e;
}

}  // namespace
}  // namespace ss::anim
