// Tests of TOF capture folders: a round trip keeps depth to the millimetre, amplitude to 1/65535,
// intrinsics, names and truth; every kind of bad folder gives a FileError naming the file.
#include "core/scan/tof_capture_io.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/png_image.hpp"
#include "core/synthetic/random.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>

namespace fs = std::filesystem;

namespace ss::scan {
namespace {

MeshData tetrahedron() {
  MeshData m;
  std::vector<TriMesh::VertexHandle> v;
  for (const auto& p : {TriMesh::Point(0, 0, 0), TriMesh::Point(1, 0, 0), TriMesh::Point(0, 1, 0),
                        TriMesh::Point(0, 0, 1)})
    v.push_back(m.mesh.add_vertex(p));
  m.mesh.add_face(v[0], v[2], v[1]);
  m.mesh.add_face(v[0], v[1], v[3]);
  m.mesh.add_face(v[0], v[3], v[2]);
  m.mesh.add_face(v[1], v[2], v[3]);
  m.labels = {2, 3, 4, 1};
  m.update_normals();
  return m;
}

TofCapture small_capture() {
  TofCapture c;
  synthetic::Rng rng(7);
  for (int v = 0; v < 2; ++v) {
    TofView view;
    view.name = "view_0" + std::to_string(v);
    view.intrinsics = {20, 16, 25.123456789, 26.5, 10.25, 8.0};
    for (int f = 0; f < 3; ++f) {
      TofFrame frame;
      for (int p = 0; p < 20 * 16; ++p) {
        // Some pixels without a return.
        frame.depth_m.push_back(p % 17 == 0 ? 0.f : rng.uniform(0.5f, 4.0f));
        frame.amplitude.push_back(p % 13 == 0 ? 1.f : rng.uniform());
      }
      view.frames.push_back(std::move(frame));
    }
    c.views.push_back(std::move(view));
  }
  TofTruth truth;
  truth.surface = tetrahedron();
  for (int v = 0; v < 2; ++v) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.rotate(Eigen::AngleAxisd(0.785398 * v, Eigen::Vector3d::UnitY()));
    pose.pretranslate(Eigen::Vector3d(0.1, -0.2, 1.3 + v));
    truth.world_to_camera.push_back(pose);
  }
  c.truth = std::move(truth);
  return c;
}

fs::path fresh_capture(const std::string& name) {
  const fs::path dir = test::output_dir("tof_capture_io") / name;
  fs::remove_all(dir);
  write_tof_capture(small_capture(), dir);
  return dir;
}

// Loading `dir` fails with a FileError whose message names `file` (and so its folder).
void expect_load_error(const fs::path& dir, const fs::path& file, const std::string& what) {
  try {
    load_tof_capture(dir);
    ADD_FAILURE() << what << ": no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos)
        << what << ": " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": not a FileError: " << e.what();
  }
}

void write_text(const fs::path& path, const std::string& text) {
  write_file_atomic(path, text);
}

TEST(TofCaptureIo, RoundTrip) {
  const TofCapture original = small_capture();
  const fs::path dir = fresh_capture("round_trip");
  EXPECT_TRUE(fs::is_regular_file(dir / "capture.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "view_01" / "intrinsics.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "view_01" / "depth_0002.png"));
  EXPECT_TRUE(fs::is_regular_file(dir / "view_01" / "amplitude_0002.png"));
  EXPECT_TRUE(fs::is_regular_file(dir / "truth" / "surface.ply"));
  EXPECT_TRUE(fs::is_regular_file(dir / "truth" / "poses.json"));
  EXPECT_EQ(png_bit_depth(dir / "view_00" / "depth_0000.png"), 16);

  const TofCapture loaded = load_tof_capture(dir);
  ASSERT_EQ(loaded.views.size(), 2u);
  for (std::size_t v = 0; v < 2; ++v) {
    const TofView& a = original.views[v];
    const TofView& b = loaded.views[v];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
    EXPECT_EQ(a.intrinsics.height, b.intrinsics.height);
    EXPECT_EQ(a.intrinsics.fx, b.intrinsics.fx);
    EXPECT_EQ(a.intrinsics.fy, b.intrinsics.fy);
    EXPECT_EQ(a.intrinsics.cx, b.intrinsics.cx);
    EXPECT_EQ(a.intrinsics.cy, b.intrinsics.cy);
    ASSERT_EQ(b.frames.size(), 3u);
    for (std::size_t f = 0; f < 3; ++f)
      for (std::size_t p = 0; p < a.frames[f].depth_m.size(); ++p) {
        ASSERT_NEAR(a.frames[f].depth_m[p], b.frames[f].depth_m[p], 0.0005 + 1e-6) << p;
        ASSERT_EQ(a.frames[f].depth_m[p] == 0, b.frames[f].depth_m[p] == 0) << p;
        ASSERT_NEAR(a.frames[f].amplitude[p], b.frames[f].amplitude[p], 0.5 / 65535 + 1e-7);
      }
  }
  ASSERT_TRUE(loaded.truth.has_value());
  ASSERT_EQ(loaded.truth->surface.mesh.n_vertices(), 4u);
  ASSERT_EQ(loaded.truth->surface.mesh.n_faces(), 4u);
  EXPECT_EQ(loaded.truth->surface.labels, original.truth->surface.labels);
  for (std::size_t v = 0; v < 2; ++v)
    EXPECT_TRUE(loaded.truth->world_to_camera[v].matrix().isApprox(
        original.truth->world_to_camera[v].matrix(), 1e-14));

  // Rewriting with fewer frames and no truth leaves nothing of the first capture behind.
  TofCapture shorter = small_capture();
  for (TofView& v : shorter.views) v.frames.resize(1);
  shorter.truth.reset();
  write_tof_capture(shorter, dir);
  EXPECT_FALSE(fs::exists(dir / "view_00" / "depth_0002.png"));
  EXPECT_FALSE(fs::exists(dir / "truth"));
  const TofCapture again = load_tof_capture(dir);
  EXPECT_EQ(again.views[0].frames.size(), 1u);
  EXPECT_FALSE(again.truth.has_value());
}

TEST(TofCaptureIo, FramesCountedWhenCaptureJsonListsNone) {
  // A converted recording may leave the counts out; frames are then the consecutive pairs.
  const fs::path dir = fresh_capture("counted");
  write_text(dir / "capture.json",
             R"({"format": "strand-studio-tof", "version": 1, "views": ["view_00", "view_01"]})");
  EXPECT_EQ(load_tof_capture(dir).views[1].frames.size(), 3u);
  fs::remove(dir / "view_01" / "depth_0001.png");
  expect_load_error(dir, dir / "view_01" / "depth_0001.png", "gap in the frames");
  fs::remove(dir / "view_01" / "depth_0002.png");
  fs::remove(dir / "view_00" / "amplitude_0002.png");
  expect_load_error(dir, dir / "view_00" / "amplitude_0002.png", "depth without amplitude");
}

TEST(TofCaptureIo, JsonErrorsInTheStudiosWords) {
  const fs::path dir = fresh_capture("json_words");
  const fs::path file = dir / "view_00" / "intrinsics.json";
  const auto message = [&] {
    try {
      load_tof_capture(dir);
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  write_text(file, R"({"width": 20, "height": 16, "fx": 1e999, "fy": 26.5, "cx": 10, "cy": 8})");
  EXPECT_EQ(message(), file.string() + ": a number is out of range ('1e999')");
  write_text(file, "{\"width\": 20,\n\"height\": 16,\n\"fx\": 25,, \"fy\": 26.5}");
  EXPECT_EQ(message(), file.string() + ":3: not valid JSON at byte 37");
}

TEST(TofCaptureIo, BadFoldersNameTheFile) {
  const auto check = [](const std::string& name,
                        const std::function<fs::path(const fs::path&)>& spoil) {
    const fs::path dir = fresh_capture(name);
    const fs::path file = spoil(dir);
    expect_load_error(dir, file, name);
  };
  check("no_folder", [](const fs::path& dir) {
    fs::remove_all(dir);
    return dir;
  });
  check("no_capture_json", [](const fs::path& dir) {
    fs::remove(dir / "capture.json");
    return dir / "capture.json";
  });
  check("malformed_capture_json", [](const fs::path& dir) {
    write_text(dir / "capture.json", "{\n  \"format\": \"strand-studio-tof\",\n  \"views\": [\n");
    return dir / "capture.json";
  });
  check("wrong_format", [](const fs::path& dir) {
    write_text(dir / "capture.json", R"({"format": "other", "version": 1, "views": ["view_00"]})");
    return dir / "capture.json";
  });
  check("newer_version", [](const fs::path& dir) {
    write_text(dir / "capture.json",
               R"({"format": "strand-studio-tof", "version": 2, "views": ["view_00"]})");
    return dir / "capture.json";
  });
  check("no_views", [](const fs::path& dir) {
    write_text(dir / "capture.json",
               R"({"format": "strand-studio-tof", "version": 1, "views": []})");
    return dir / "capture.json";
  });
  check("escaping_view_name", [](const fs::path& dir) {
    write_text(dir / "capture.json",
               R"({"format": "strand-studio-tof", "version": 1, "views": ["../view_00"]})");
    return dir / "capture.json";
  });
  check("missing_view_folder", [](const fs::path& dir) {
    fs::remove_all(dir / "view_01");
    return dir / "view_01";
  });
  check("no_intrinsics", [](const fs::path& dir) {
    fs::remove(dir / "view_01" / "intrinsics.json");
    return dir / "view_01" / "intrinsics.json";
  });
  // Bad intrinsics of the first view: each is named by that file.
  const std::pair<const char*, const char*> bad_intrinsics[] = {
      {"malformed_intrinsics", "{\"width\": 20, \"height\": "},
      {"nan_intrinsics",
       R"({"width": 20, "height": 16, "fx": NaN, "fy": 26.5, "cx": 10, "cy": 8})"},
      {"negative_focal_length",
       R"({"width": 20, "height": 16, "fx": -25, "fy": 26.5, "cx": 10, "cy": 8})"},
      {"negative_principal_point",
       R"({"width": 20, "height": 16, "fx": 25, "fy": 26.5, "cx": -10, "cy": 8})"},
      {"missing_key", R"({"width": 20, "height": 16, "fx": 25, "fy": 26.5, "cx": 10})"},
      {"string_value", R"({"width": 20, "height": "16", "fx": 25, "fy": 26.5, "cx": 10, "cy": 8})"},
  };
  for (const auto& [name, json] : bad_intrinsics)
    check(name, [json = std::string(json)](const fs::path& dir) {
      write_text(dir / "view_00" / "intrinsics.json", json);
      return dir / "view_00" / "intrinsics.json";
    });
  check("size_not_matching_intrinsics", [](const fs::path& dir) {
    write_text(dir / "view_01" / "intrinsics.json",
               R"({"width": 21, "height": 16, "fx": 25, "fy": 26.5, "cx": 10, "cy": 8})");
    return dir / "view_01" / "depth_0000.png";
  });
  check("depth_amplitude_sizes_differ", [](const fs::path& dir) {
    write_png(dir / "view_01" / "amplitude_0001.png",
              Image16{10, 8, 1, std::vector<std::uint16_t>(80, 100)});
    return dir / "view_01" / "amplitude_0001.png";
  });
  check("eight_bit_depth", [](const fs::path& dir) {
    write_png(dir / "view_00" / "depth_0001.png",
              Image8{20, 16, 1, std::vector<std::uint8_t>(320, 200)});
    return dir / "view_00" / "depth_0001.png";
  });
  check("rgb_depth", [](const fs::path& dir) {
    write_png(dir / "view_00" / "depth_0001.png",
              Image16{20, 16, 3, std::vector<std::uint16_t>(960, 200)});
    return dir / "view_00" / "depth_0001.png";
  });
  check("truncated_depth", [](const fs::path& dir) {
    const fs::path p = dir / "view_00" / "depth_0002.png";
    const std::vector<std::uint8_t> bytes = read_file_bytes(p);
    write_file_atomic(p, std::span<const std::uint8_t>(bytes.data(), bytes.size() / 2));
    return p;
  });
  check("missing_depth_frame", [](const fs::path& dir) {
    fs::remove(dir / "view_01" / "depth_0002.png");
    return dir / "view_01" / "depth_0002.png";
  });
  check("missing_amplitude_frame", [](const fs::path& dir) {
    fs::remove(dir / "view_00" / "amplitude_0000.png");
    return dir / "view_00" / "amplitude_0000.png";
  });
  check("missing_truth_surface", [](const fs::path& dir) {
    fs::remove(dir / "truth" / "surface.ply");
    return dir / "truth" / "surface.ply";
  });
  check("truth_poses_for_other_views", [](const fs::path& dir) {
    write_text(dir / "truth" / "poses.json", R"({"views": [{"name": "view_00",
      "world_to_camera": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]})");
    return dir / "truth" / "poses.json";
  });
  check("truth_pose_not_rigid", [](const fs::path& dir) {
    const std::string m = R"([[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]])";
    write_text(dir / "truth" / "poses.json",
               R"({"views": [{"name": "view_00", "world_to_camera": )" + m +
                   R"(}, {"name": "view_01", "world_to_camera": )" + m + "}]}");
    return dir / "truth" / "poses.json";
  });
}

TEST(TofCaptureIo, MalformedJsonReportsTheLine) {
  const fs::path dir = fresh_capture("json_line");
  write_text(dir / "capture.json",
             "{\n  \"format\": \"strand-studio-tof\",\n  \"version\": 1,,\n}");
  try {
    load_tof_capture(dir);
    FAIL() << "no error";
  } catch (const FileError& e) {
    ASSERT_TRUE(e.line().has_value()) << e.what();
    EXPECT_EQ(*e.line(), 3u) << e.what();
  }
}

TEST(TofCaptureIo, WriterRefusesWhatTheFormatCannotHold) {
  const fs::path dir = test::output_dir("tof_capture_io") / "refused";
  fs::remove_all(dir);
  const auto expect_refused = [&](const TofCapture& c, const std::string& file_part) {
    try {
      write_tof_capture(c, dir);
      ADD_FAILURE() << file_part << ": no error";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(file_part), std::string::npos) << e.what();
    }
  };
  expect_refused(TofCapture{}, "capture.json");
  TofCapture c = small_capture();
  c.views[1].frames[2].depth_m[5] = NAN;
  expect_refused(c, "depth_0002.png");
  c = small_capture();
  c.views[0].frames[1].depth_m[3] = -1.f;
  expect_refused(c, "depth_0001.png");
  c = small_capture();
  c.views[0].frames[0].amplitude[3] = 1.5f;
  expect_refused(c, "amplitude_0000.png");
  c = small_capture();
  c.views[0].frames[0].amplitude.pop_back();
  expect_refused(c, "amplitude_0000.png");
  c = small_capture();
  c.views[1].intrinsics.fx = NAN;
  expect_refused(c, "intrinsics.json");
  c = small_capture();
  c.views[1].name = c.views[0].name;
  expect_refused(c, "capture.json");
  c = small_capture();
  c.views[1].name = "../elsewhere";
  expect_refused(c, "capture.json");
  c = small_capture();
  c.truth->world_to_camera.pop_back();
  expect_refused(c, "poses.json");
  EXPECT_FALSE(fs::exists(dir / "capture.json"));
}

}  // namespace
}  // namespace ss::scan
