#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/png_image.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>

namespace fs = std::filesystem;

namespace ss {
namespace {

fs::path out_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = test::output_dir("image_file") / (info ? info->name() : "shared");
  fs::create_directories(dir);
  return dir;
}

void spit(const fs::path& p, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::uint8_t> encode(const std::string& ext, const cv::Mat& m,
                                 const std::vector<int>& params = {}) {
  std::vector<std::uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, m, bytes, params));
  return bytes;
}

// A BGR test pattern: channel values that tell R, G and B apart.
cv::Mat pattern(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<uchar>(x * 3), static_cast<uchar>(y * 5),
                                        static_cast<uchar>(200 - x));
  return m;
}

void expect_file_error(const fs::path& p, const std::string& needle,
                       const std::function<void()>& read) {
  try {
    read();
    ADD_FAILURE() << p << ": no error";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), p);
    EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ImageFile, ReadsEveryFormatAsRgb) {
  const fs::path dir = out_dir();
  const cv::Mat bgr = pattern(23, 17);
  for (const std::string ext : {".png", ".bmp", ".tiff", ".tif"}) {
    const fs::path p = dir / ("pattern" + ext);
    spit(p, encode(ext, bgr));
    const RgbImage im = read_rgb_image(p);
    ASSERT_EQ(im.width, 23) << ext;
    ASSERT_EQ(im.height, 17) << ext;
    for (int y = 0; y < 17; ++y)
      for (int x = 0; x < 23; ++x) {
        const float* px = &im.pixels[3 * (y * 23 + x)];
        EXPECT_EQ(px[0], 200 - x) << ext;  // R
        EXPECT_EQ(px[1], y * 5) << ext;    // G
        EXPECT_EQ(px[2], x * 3) << ext;    // B
      }
  }
  // JPEG is lossy: close, in the right channel order.
  const fs::path jpg = dir / "pattern.jpg";
  spit(jpg, encode(".jpg", bgr, {cv::IMWRITE_JPEG_QUALITY, 100}));
  const RgbImage j = read_rgb_image(jpg);
  ASSERT_EQ(j.width, 23);
  double err = 0.0;
  for (int i = 0; i < 23 * 17; ++i) {
    const cv::Vec3b v = bgr.at<cv::Vec3b>(i / 23, i % 23);
    err += std::abs(j.pixels[3 * i] - v[2]) + std::abs(j.pixels[3 * i + 2] - v[0]);
  }
  EXPECT_LT(err / (2 * 23 * 17), 6.0);
}

TEST(ImageFile, GreyAlphaAndSixteenBit) {
  const fs::path dir = out_dir();
  write_png(dir / "grey.png", Image8{3, 2, 1, {0, 10, 20, 30, 40, 255}});
  write_png(dir / "ga.png", Image8{2, 1, 2, {50, 0, 60, 255}});
  write_png(dir / "rgba.png", Image8{1, 1, 4, {1, 2, 3, 0}});
  write_png(dir / "g16.png", Image16{3, 1, 1, {0, 257, 65535}});
  write_png(dir / "rgb16.png", Image16{1, 1, 3, {65535, 32896, 514}});
  const RgbImage g = read_rgb_image(dir / "grey.png");
  EXPECT_EQ(g.pixels, (std::vector<float>{0, 0, 0, 10, 10, 10, 20, 20, 20, 30, 30, 30, 40, 40, 40,
                                          255, 255, 255}));
  EXPECT_EQ(read_rgb_image(dir / "ga.png").pixels, (std::vector<float>{50, 50, 50, 60, 60, 60}));
  EXPECT_EQ(read_rgb_image(dir / "rgba.png").pixels, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(read_rgb_image(dir / "g16.png").pixels,
            (std::vector<float>{0, 0, 0, 1, 1, 1, 255, 255, 255}));
  const RgbImage c = read_rgb_image(dir / "rgb16.png");
  EXPECT_FLOAT_EQ(c.pixels[0], 255.0f);
  EXPECT_FLOAT_EQ(c.pixels[1], 128.0f);
  EXPECT_FLOAT_EQ(c.pixels[2], 2.0f);
  cv::Mat t16(2, 2, CV_16UC3, cv::Scalar(257 * 4, 257 * 5, 257 * 6));
  spit(dir / "t16.tiff", encode(".tiff", t16));
  EXPECT_EQ(read_rgb_image(dir / "t16.tiff").pixels[0], 6.0f);
}

TEST(ImageFile, MasksAreGrey) {
  const fs::path dir = out_dir();
  write_png(dir / "m.png", Image8{3, 1, 1, {0, 127, 255}});
  write_png(dir / "c.png", Image8{3, 1, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255}});
  write_png(dir / "m16.png", Image16{2, 1, 1, {65535, 32768}});
  const MaskImage m = read_mask_image(dir / "m.png");
  EXPECT_EQ(m.pixels, (std::vector<std::uint8_t>{0, 127, 255}));
  EXPECT_FALSE(m.inside(1, 0));
  EXPECT_TRUE(m.inside(2, 0));
  EXPECT_EQ(read_mask_image(dir / "c.png").pixels, (std::vector<std::uint8_t>{76, 150, 29}));
  EXPECT_EQ(read_mask_image(dir / "m16.png").pixels, (std::vector<std::uint8_t>{255, 128}));
  cv::Mat bmp(4, 4, CV_8UC1, cv::Scalar(200));
  spit(dir / "m.bmp", encode(".bmp", bmp));
  EXPECT_EQ(read_mask_image(dir / "m.bmp").pixels, std::vector<std::uint8_t>(16, 200));
}

TEST(ImageFile, FloatTiffRoundTrip) {
  const fs::path p = out_dir() / "var.tiff";
  FloatImage im{7, 5, {}};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int i = 0; i < 35; ++i) im.pixels.push_back(u(rng));
  im.pixels[0] = 1e-30f;
  im.pixels[1] = 3.4e38f;
  im.pixels[2] = 0.0f;
  write_float_tiff(p, im);
  const FloatImage back = read_float_tiff(p);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.pixels, im.pixels);
  // Overwrites in place, leaving no temporary behind.
  im.pixels[3] = 42.0f;
  write_float_tiff(p, im);
  EXPECT_EQ(read_float_tiff(p).pixels[3], 42.0f);
  int files = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
  // OpenCV reads it back too (the documented interchange).
  const cv::Mat m = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(m.type(), CV_32FC1);
  EXPECT_EQ(m.at<float>(0, 3), 42.0f);
}

TEST(ImageFile, WriteErrors) {
  const fs::path dir = out_dir();
  EXPECT_THROW(write_float_tiff(dir / "e.tiff", FloatImage{}), FileError);
  EXPECT_THROW(write_float_tiff(dir / "e.tiff", FloatImage{2, 2, {1, 2, 3}}), FileError);
  EXPECT_THROW(write_float_tiff(dir / "no" / "such" / "dir" / "e.tiff", FloatImage{1, 1, {1}}),
               FileError);
  EXPECT_FALSE(fs::exists(dir / "e.tiff"));
}

TEST(ImageFile, BadFilesNameTheFile) {
  const fs::path dir = out_dir();
  const fs::path missing = dir / "missing.png";
  expect_file_error(missing, "cannot open", [&] { read_rgb_image(missing); });
  const fs::path text = dir / "notes.png";
  spit(text, {'h', 'e', 'l', 'l', 'o', '\n'});
  expect_file_error(text, "not an image", [&] { read_rgb_image(text); });
  expect_file_error(text, "not an image", [&] { read_mask_image(text); });
  const fs::path empty = dir / "empty.jpg";
  spit(empty, {});
  expect_file_error(empty, "empty", [&] { read_rgb_image(empty); });
  expect_file_error(dir, "not a regular file", [&] { read_rgb_image(dir); });

  const cv::Mat bgr = pattern(40, 30);
  const std::vector<std::uint8_t> png = encode(".png", bgr), jpg = encode(".jpg", bgr),
                                  bmp = encode(".bmp", bgr), tif = encode(".tiff", bgr);
  struct Cut {
    std::string name;
    const std::vector<std::uint8_t>* bytes;
    std::string needle;
  };
  for (const Cut& c : {Cut{"cut.png", &png, "truncated"}, Cut{"cut.jpg", &jpg, "truncated"},
                       Cut{"cut.bmp", &bmp, "truncated"}, Cut{"cut.tiff", &tif, "truncated"}}) {
    for (double keep : {0.1, 0.5, 0.97}) {
      const fs::path p = dir / c.name;
      spit(p, std::vector<std::uint8_t>(
                  c.bytes->begin(), c.bytes->begin() + static_cast<long>(keep * c.bytes->size())));
      expect_file_error(p, c.needle, [&] { read_rgb_image(p); });
    }
  }
  // A truncated file reports where it ends.
  const fs::path cut = dir / "cut_offset.png";
  spit(cut, std::vector<std::uint8_t>(png.begin(), png.begin() + 100));
  try {
    read_rgb_image(cut);
    FAIL();
  } catch (const FileError& e) {
    ASSERT_TRUE(e.offset().has_value()) << e.what();
    EXPECT_EQ(*e.offset(), 100u);
  }
  // A header claiming an absurd size is refused before decoding.
  std::vector<std::uint8_t> huge = png;
  huge[16] = 0x00, huge[17] = 0x01, huge[18] = 0x00, huge[19] = 0x00;  // width 65536
  spit(dir / "huge.png", huge);
  expect_file_error(dir / "huge.png", "larger than", [&] { read_rgb_image(dir / "huge.png"); });
  // Float TIFF reader: other sample types and formats.
  spit(dir / "rgb8.tiff", tif);
  expect_file_error(dir / "rgb8.tiff", "32-bit float", [&] { read_float_tiff(dir / "rgb8.tiff"); });
  spit(dir / "var.png", png);
  expect_file_error(dir / "var.png", "not a TIFF", [&] { read_float_tiff(dir / "var.png"); });
  // A float photo is not a photo.
  spit(dir / "float.tiff", encode(".tiff", cv::Mat(3, 3, CV_32FC1, cv::Scalar(1.0f))));
  expect_file_error(dir / "float.tiff", "32-bit float",
                    [&] { read_rgb_image(dir / "float.tiff"); });
}

// PNG, JPEG and TIFF decode through libpng, libjpeg and libtiff directly; the samples are those
// OpenCV's own decoders give (grey and colour, 8 and 16 bits, baseline and progressive JPEG,
// uncompressed and LZW TIFF, float TIFF).
TEST(ImageFile, DirectDecodersMatchOpenCv) {
  const fs::path dir = out_dir();
  cv::Mat grey(21, 34, CV_8UC1), deep(19, 23, CV_16UC1), deep_colour(17, 13, CV_16UC3);
  for (int i = 0; i < grey.rows * grey.cols; ++i) grey.data[i] = static_cast<uchar>(i * 7);
  for (int i = 0; i < deep.rows * deep.cols; ++i)
    deep.ptr<std::uint16_t>(0)[i] = static_cast<std::uint16_t>(i * 997);
  for (int i = 0; i < deep_colour.rows * deep_colour.cols * 3; ++i)
    deep_colour.ptr<std::uint16_t>(0)[i] = static_cast<std::uint16_t>(i * 1201);
  const std::vector<int> lzw = {cv::IMWRITE_TIFF_COMPRESSION, 5};
  struct Case {
    std::string name;
    std::vector<std::uint8_t> bytes;
  };
  const std::vector<Case> cases = {
      {"colour.jpg", encode(".jpg", pattern(37, 23), {cv::IMWRITE_JPEG_QUALITY, 85})},
      {"progressive.jpg", encode(".jpg", pattern(40, 30),
                                 {cv::IMWRITE_JPEG_PROGRESSIVE, 1, cv::IMWRITE_JPEG_QUALITY, 70})},
      {"grey.jpg", encode(".jpg", grey)},
      {"colour.png", encode(".png", pattern(37, 23))},
      {"grey.png", encode(".png", grey)},
      {"deep.png", encode(".png", deep)},
      {"colour.tiff", encode(".tiff", pattern(37, 23), {cv::IMWRITE_TIFF_COMPRESSION, 1})},
      {"colour_lzw.tiff", encode(".tiff", pattern(37, 23), lzw)},
      {"grey.tiff", encode(".tiff", grey)},
      {"deep.tiff", encode(".tiff", deep)},
      {"deep_colour.tiff", encode(".tiff", deep_colour, lzw)}};
  for (const Case& c : cases) {
    spit(dir / c.name, c.bytes);
    const cv::Mat m = cv::imdecode(cv::Mat(1, static_cast<int>(c.bytes.size()), CV_8U,
                                           const_cast<std::uint8_t*>(c.bytes.data())),
                                   cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(m.empty()) << c.name;
    const RgbImage got = read_rgb_image(dir / c.name);
    ASSERT_EQ(got.width, m.cols) << c.name;
    ASSERT_EQ(got.height, m.rows) << c.name;
    const double scale = m.depth() == CV_16U ? 1.0 / 257.0 : 1.0;
    double worst = 0;
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x)
        for (int k = 0; k < 3; ++k) {
          const int ch = m.channels(), src = ch <= 2 ? 0 : 2 - k;  // OpenCV: B, G, R
          const double expected =
              scale * (m.depth() == CV_16U ? m.ptr<std::uint16_t>(y)[x * ch + src]
                                           : m.ptr<std::uint8_t>(y)[x * ch + src]);
          const float v = got.pixels[3 * (static_cast<std::size_t>(y) * got.width + x) + k];
          worst = std::max(worst, std::abs(v - expected));
        }
    EXPECT_LT(worst, 1e-3) << c.name;
  }
  // Float TIFF as OpenCV writes and reads it.
  cv::Mat variance(9, 14, CV_32FC1);
  for (int i = 0; i < variance.rows * variance.cols; ++i)
    variance.ptr<float>(0)[i] = 0.001f * static_cast<float>(i * i);
  spit(dir / "variance.tiff", encode(".tiff", variance));
  const FloatImage f = read_float_tiff(dir / "variance.tiff");
  ASSERT_EQ(f.width, variance.cols);
  for (int i = 0; i < variance.rows * variance.cols; ++i)
    EXPECT_EQ(f.pixels[static_cast<std::size_t>(i)], variance.ptr<float>(0)[i]);
}

TEST(ImageFile, ImageExtensions) {
  for (const char* ok : {"a.png", "b.JPG", "c.jpeg", "d.Tif", "e.tiff", "f.bmp", "dir/x.PNG"})
    EXPECT_TRUE(is_image_file_name(ok)) << ok;
  for (const char* no : {"a.txt", "b", "c.png.bak", ".png", "d.gif", "e.npy"})
    EXPECT_FALSE(is_image_file_name(no)) << no;
}

}  // namespace
}  // namespace ss
