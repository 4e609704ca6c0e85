// The hostile-file cases, each with the exact message a user sees: one line that names the file
// (and line or offset), in the studio's words, at most 200 characters after the location, with
// tokens quoted short and escaped, and nothing from a library printed on the side.
#include "core/anim/pose_track_io.hpp"
#include "core/capture/capture_folder.hpp"
#include "core/io/colmap_model.hpp"
#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/mesh_file.hpp"
#include "core/io/obj_polylines.hpp"
#include "core/io/png_image.hpp"
#include "core/scan/tof_capture_io.hpp"
#include "support/damaged_png.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <functional>
#include <string>

namespace ss {
namespace {

namespace fs = std::filesystem;

fs::path dir() {
  static const fs::path d = test::output_dir("reader_messages");
  return d;
}

fs::path write_text(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

// The FileError read() throws, with what it printed on stderr meanwhile.
struct Failure {
  std::string what, message, stderr_text;
};
Failure failure_of(const std::function<void()>& read) {
  Failure f;
  testing::internal::CaptureStderr();
  try {
    read();
    f.what = "no error";
  } catch (const FileError& e) {
    f.what = e.what();
    f.message = e.message();
  }
  f.stderr_text = testing::internal::GetCapturedStderr();
  EXPECT_LE(f.message.size(), 200u) << f.message;
  EXPECT_EQ(f.what.find('\n'), std::string::npos) << f.what;
  return f;
}

// A 16x16 grey mask damaged so that only the inflater notices (support/damaged_png.hpp).
fs::path damaged_png(const std::string& name) {
  const fs::path p = dir() / name;
  Image8 mask{16, 16, 1, std::vector<std::uint8_t>(256, 0)};
  for (int i = 0; i < 256; i += 3) mask.pixels[static_cast<std::size_t>(i)] = 255;
  write_png(p, mask);
  test::damage_png_image_data(p);
  return p;
}

// 1. A damaged mask: one message in the studio's words, libpng silent.
TEST(ReaderMessages, DamagedPngMaskIsOneMessageAndLibpngIsSilent) {
  const fs::path p = damaged_png("damaged_mask.png");
  for (const auto& read : std::vector<std::function<void()>>{[&] { (void)read_mask_image(p); },
                                                             [&] { (void)read_rgb_image(p); },
                                                             [&] { (void)read_png8(p); }}) {
    const Failure f = failure_of(read);
    EXPECT_EQ(f.what, p.string() +
                          "@59: the compressed PNG image data is damaged (libpng: "
                          "IDAT: invalid code lengths set)");
    EXPECT_EQ(f.stderr_text, "");
  }
}

// 1, for photos: libjpeg's "Corrupt JPEG data" is an error in the studio's words, not a warning
// on stderr over a patched-up picture.
TEST(ReaderMessages, DamagedJpegIsOneMessageAndLibjpegIsSilent) {
  cv::Mat photo(32, 48, CV_8UC3);
  for (int i = 0; i < photo.rows * photo.cols * 3; ++i) photo.data[i] = static_cast<uchar>(i * 13);
  std::vector<std::uint8_t> b;
  cv::imencode(".jpg", photo, b, {cv::IMWRITE_JPEG_QUALITY, 90});
  // Flip the low bit of every seventh byte of the entropy-coded data (never making a marker).
  std::size_t sos = 0;
  while (sos + 1 < b.size() && !(b[sos] == 0xff && b[sos + 1] == 0xda)) ++sos;
  const std::size_t data = sos + 2 + ((std::size_t{b[sos + 2]} << 8) | b[sos + 3]);
  for (std::size_t k = data + 5; k + 10 < b.size(); k += 7)
    if (b[k] < 0xfe && b[k - 1] != 0xff) b[k] ^= 0x01;
  const fs::path p = dir() / "damaged.jpg";
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  const Failure f = failure_of([&] { (void)read_rgb_image(p); });
  EXPECT_EQ(f.stderr_text, "");
  EXPECT_EQ(f.what.rfind(p.string() + "@", 0), 0u) << f.what;
  EXPECT_NE(f.what.find(": the JPEG data is damaged (libjpeg: Corrupt JPEG data: "),
            std::string::npos)
      << f.what;
}

// 1, for TIFF: libtiff's and OpenCV's complaints stay off stderr; one message says why.
TEST(ReaderMessages, UnsupportedTiffIsOneMessageAndSilent) {
  FloatImage variance{5, 3, std::vector<float>(15, 0.5f)};
  const fs::path p = dir() / "channels.tiff";
  write_float_tiff(p, variance);
  std::vector<std::uint8_t> b;
  {
    std::ifstream in(p, std::ios::binary);
    b.assign(std::istreambuf_iterator<char>(in), {});
  }
  // SamplesPerPixel (tag 277) of the first directory set to 17409.
  const std::uint32_t ifd = b[4] | (b[5] << 8) | (b[6] << 16) | (std::uint32_t{b[7]} << 24);
  const unsigned entries = b[ifd] | (b[ifd + 1] << 8);
  for (unsigned i = 0; i < entries; ++i) {
    std::uint8_t* e = &b[ifd + 2 + 12 * i];
    if ((e[0] | (e[1] << 8)) == 277) {
      e[8] = 0x01;
      e[9] = 0x44;
    }
  }
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  for (const auto& read : std::vector<std::function<void()>>{[&] { (void)read_float_tiff(p); },
                                                             [&] { (void)read_rgb_image(p); }}) {
    const Failure f = failure_of(read);
    EXPECT_EQ(f.stderr_text, "");
    EXPECT_EQ(f.what.rfind(p.string() + ": ", 0), 0u) << f.what;
  }
}

// 1, for BMP: what OpenCV's decoder would assert on (and print) is checked first.
TEST(ReaderMessages, UnsupportedBmpIsOneMessageAndSilent) {
  cv::Mat grey(4, 6, CV_8UC1, cv::Scalar(90));
  std::vector<std::uint8_t> b;
  cv::imencode(".bmp", grey, b);
  const fs::path rle = dir() / "rle.bmp", no_header = dir() / "no_header.bmp";
  std::vector<std::uint8_t> r = b;
  r[30] = 1;  // BI_RLE8
  std::ofstream(rle, std::ios::binary)
      .write(reinterpret_cast<const char*>(r.data()), static_cast<std::streamsize>(r.size()));
  std::vector<std::uint8_t> h = b;
  h[14] = h[15] = h[16] = h[17] = 0;  // header size 0
  std::ofstream(no_header, std::ios::binary)
      .write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size()));
  const Failure f = failure_of([&] { (void)read_rgb_image(rle); });
  EXPECT_EQ(f.what, rle.string() +
                        "@28: unsupported BMP: 8 bits per pixel, compression 1 "
                        "(uncompressed 1 to 32 bits are read)");
  EXPECT_EQ(f.stderr_text, "");
  const Failure g = failure_of([&] { (void)read_rgb_image(no_header); });
  EXPECT_EQ(g.what, no_header.string() + "@14: unsupported BMP header size 0");
  EXPECT_EQ(g.stderr_text, "");
}

// 2. COLMAP text with lone CR line ends reads as LF does; a model of no images says so.
TEST(ReaderMessages, ColmapLoneCrLineEndsAndNoImages) {
  const fs::path capture = dir() / "colmap_cr";
  fs::remove_all(capture);
  Image8 photo{64, 48, 3, std::vector<std::uint8_t>(64 * 48 * 3, 90)};
  fs::create_directories(capture / "images");
  write_png(capture / "images" / "a.png", photo);
  write_text("colmap_cr/sparse/0/cameras.txt", "# cameras\r1 PINHOLE 64 48 50 50 32 24\r");
  write_text("colmap_cr/sparse/0/images.txt", "# images\r1 1 0 0 0 0 0 2 1 a.png\r\r");
  const CaptureFolder folder = scan_capture_folder(capture);
  ASSERT_EQ(folder.rig.cameras.size(), 1u);
  EXPECT_EQ(folder.rig.cameras[0].name, "a.png");

  const fs::path images = write_text("colmap_cr/sparse/0/images.txt", "# images\r# none\r");
  EXPECT_EQ(failure_of([&] { (void)scan_capture_folder(capture); }).what,
            images.string() + ": no images in the model");
}

// 3. A number beyond a double in JSON names the file, the line and the number.
TEST(ReaderMessages, JsonNumberOverflowNamesTheFile) {
  fs::remove_all(dir() / "tof");
  fs::create_directories(dir() / "tof" / "view_00");
  write_text("tof/capture.json",
             R"({"format": "strand-studio-tof", "version": 1, "views": ["view_00"]})");
  const fs::path intrinsics = write_text(
      "tof/view_00/intrinsics.json",
      "{\"width\": 4, \"height\": 3,\r\n \"fx\": 1e999, \"fy\": 5, \"cx\": 2, \"cy\": 1.5}");
  EXPECT_EQ(failure_of([&] { (void)scan::load_tof_capture(dir() / "tof"); }).what,
            intrinsics.string() + ": a number is out of range ('1e999')");
}

// 4. A 200,000-character token is quoted short, in every text reader.
TEST(ReaderMessages, HugeTokensAreQuotedShort) {
  const std::string huge(200000, '7');
  const std::string quoted = "'" + std::string(40, '7') + "...' (200000 bytes)";
  const fs::path obj = write_text("huge.obj", "v 0 0 " + huge + "x\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(obj); }).what,
            obj.string() + ":1: vertex coordinate '" + std::string(40, '7') +
                "...' (200001 bytes) is not a number");
  const fs::path ply =
      write_text("huge.ply",
                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 "property float z\nend_header\n0 0 " +
                     huge + "\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(ply); }).what,
            ply.string() + ":8: " + quoted + " is out of range");
  const fs::path csv = write_text("huge.csv", "qw,qx,qy,qz\n" + huge + ",0,0,0\n");
  EXPECT_EQ(failure_of([&] { (void)anim::read_pose_track(csv); }).what,
            csv.string() + ":2: column qw: " + quoted + " is out of range");
  const fs::path model = dir() / "colmap_huge";
  write_text("colmap_huge/cameras.txt", "1 PINHOLE 64 48 " + huge + "x 50 32 24\n");
  write_text("colmap_huge/images.txt", "1 1 0 0 0 0 0 2 1 a.png\n\n");
  EXPECT_EQ(failure_of([&] { (void)read_colmap_model(model); }).what,
            (model / "cameras.txt").string() + ":1: camera parameter '" + std::string(40, '7') +
                "...' (200001 bytes) is not a number");
}

// 5. Control bytes inside a token are escaped.
TEST(ReaderMessages, ControlBytesAreEscaped) {
  const fs::path obj = write_text("control.obj",
                                  "v 0 0 0.9\x02"
                                  "99\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(obj); }).what,
            obj.string() + ":1: vertex coordinate '0.9\\x0299' is not a number");
}

// 6. Indices as integers, OpenMesh silent, out-of-range numbers and properties named, a CSV
// whose line ends became tabs.
TEST(ReaderMessages, SmallerCases) {
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n";
  const fs::path negative = write_text("negative.ply", header + "3 0 1 -2147483648\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(negative); }).what,
            negative.string() + ":13: face 0 refers to vertex -2147483648 of 3");
  const fs::path two = write_text("two.ply", header + "2\n0 1\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(two); }).what,
            two.string() + ":13: face 0 has fewer than 3 vertices");

  // Two faces sharing an edge the same way round: OpenMesh refuses, quietly.
  const fs::path complex_edge =
      write_text("complex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 1 3\n");
  const Failure f = failure_of([&] { (void)read_mesh_file(complex_edge); });
  EXPECT_EQ(f.stderr_text, "");
  EXPECT_EQ(f.what.rfind(complex_edge.string() + ":", 0), 0u) << f.what;

  const fs::path tiny = write_text("tiny.obj", "v 0 0 1e-400\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(tiny); }).what,
            tiny.string() + ":1: vertex coordinate '1e-400' is out of range");

  const fs::path label =
      write_text("label.ply",
                 "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                 "property float z\nproperty uchar label\nend_header\n0 0 0 556\n");
  EXPECT_EQ(failure_of([&] { (void)read_mesh_file(label); }).what,
            label.string() + ":9: property 'label': integer '556' is out of range of uchar");

  const fs::path tabs =
      write_text("tabs.csv", "frame\tqw\tqx\tqy\tqz\t0\t1\t0\t0\t0\t1\t1\t0\t0\t0\t");
  EXPECT_EQ(failure_of([&] { (void)anim::read_pose_track(tabs); }).what,
            tabs.string() +
                ":1: one line, 15 columns: the header holds numbers (column 8 is '0'), as if "
                "the line ends had become separators");
}

}  // namespace
}  // namespace ss
