// The overlapped orientation job (read ahead, written behind): maps and files bit-identical to
// the kernel's, errors reported per photo without half-written outputs, and no hang when a
// stage fails or the job is cancelled.
#include <gtest/gtest.h>

#include "core/io/file_error.hpp"
#include "core/io/image_file.hpp"
#include "core/io/orientation_map_file.hpp"
#include "core/io/png_image.hpp"
#include "core/orientation/orientation_job.hpp"
#include "support/test_paths.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <future>
#include <numbers>
#include <random>
#include <thread>

namespace ss {
namespace {

namespace fs = std::filesystem;

// Wavy stripes with noise: every bin and a spread of variances occur.
Image8 synthetic_photo(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 12.0);
  Image8 im{w, h, 3, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double angle = 0.9 * std::sin(x / 11.0) + 0.7 * std::cos(y / 13.0) + seed;
      const double v =
          120 + 70 * std::sin(1.4 * (x * std::cos(angle) - y * std::sin(angle))) + noise(rng);
      for (int c = 0; c < 3; ++c)
        im.pixels[(static_cast<std::size_t>(y) * w + x) * 3 + c] =
            static_cast<std::uint8_t>(std::clamp(v * (1.0 - 0.15 * c), 0.0, 255.0));
    }
  return im;
}

Image8 disc_mask(int w, int h) {
  Image8 m{w, h, 1, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h, 0)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x - w / 2.0, y - h / 2.0) < 0.4 * std::min(w, h))
        m.pixels[static_cast<std::size_t>(y) * w + x] = 255;
  return m;
}

OrientationOutputs outputs_in(const fs::path& out, const std::string& stem) {
  return {out / "orientation" / (stem + ".png"), out / "variance" / (stem + ".tiff"),
          out / "preview" / (stem + ".png")};
}

void make_output_folders(const fs::path& out) {
  for (const char* sub : {"orientation", "variance", "preview"}) fs::create_directories(out / sub);
}

// Bitwise equality of float arrays (EXPECT_EQ on floats would accept -0 == 0).
bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Confidence as the fit reads it from a variance map: 1 / Var^2.
std::vector<float> confidence(const std::vector<float>& variance) {
  std::vector<float> c(variance.size());
  for (std::size_t i = 0; i < c.size(); ++i) c[i] = 1.0f / (variance[i] * variance[i]);
  return c;
}

// Runs `f` and fails (instead of hanging the suite) when it takes more than a minute.
template <class F>
auto within_a_minute(F&& f) {
  auto done = std::async(std::launch::async, std::forward<F>(f));
  if (done.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    ADD_FAILURE() << "the orientation job hangs";
    std::abort();
  }
  return done.get();
}

bool has_temporaries(const fs::path& dir) {
  for (const auto& sub : fs::recursive_directory_iterator(dir))
    if (sub.path().filename().string().find(".tmp-") != std::string::npos) return true;
  return false;
}

TEST(OrientationPipeline, MapsAndFilesAreBitIdenticalToTheKernel) {
  const fs::path dir = test::fresh_output_dir("orientation_pipeline", "identical");
  const fs::path out = dir / "out";
  make_output_folders(out);
  // Sizes that are no multiple of the 128-pixel tiles, one smaller than the kernels, one masked.
  const std::vector<std::pair<int, int>> sizes = {{200, 150}, {67, 45}, {131, 260}, {12, 9}};
  std::vector<OrientationPhoto> photos;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const auto [w, h] = sizes[k];
    const std::string stem = "p" + std::to_string(k);
    OrientationPhoto p;
    p.image = dir / (stem + ".png");
    write_png(p.image, synthetic_photo(w, h, static_cast<unsigned>(k)));
    if (k == 2) {
      p.mask_file = dir / (stem + "_mask.png");
      write_png(p.mask_file, disc_mask(w, h));
    }
    p.outputs = outputs_in(out, stem);
    photos.push_back(p);
  }
  OrientationJobOptions options;
  options.threads = 2;
  const auto results = within_a_minute([&] { return run_orientation_job(photos, options); });
  ASSERT_EQ(results.size(), photos.size());
  for (std::size_t k = 0; k < photos.size(); ++k) {
    SCOPED_TRACE(photos[k].image.string());
    ASSERT_TRUE(results[k].error.empty()) << results[k].error;
    // The reference: the existing kernel on the same photo, sequentially, default options.
    MaskImage mask;
    OrientationOptions o;
    if (!photos[k].mask_file.empty()) {
      mask = read_mask_image(photos[k].mask_file);
      o.mask = &mask;
    }
    const OrientationMap expected = compute_orientation_map(read_rgb_image(photos[k].image), o);
    const OrientationMap& got = results[k].map;
    EXPECT_EQ(got.width, expected.width);
    EXPECT_EQ(got.height, expected.height);
    EXPECT_EQ(got.bins, expected.bins);
    EXPECT_TRUE(same_bits(got.variance, expected.variance));
    // The files hold the same bits: orientation, variance and so confidence.
    const OrientationMap file =
        read_orientation_map(photos[k].outputs.orientation_png, photos[k].outputs.variance_tiff);
    EXPECT_EQ(file.bins, expected.bins);
    EXPECT_TRUE(same_bits(file.variance, expected.variance));
    EXPECT_TRUE(same_bits(confidence(file.variance), confidence(expected.variance)));
    // OpenCV reads the TIFF the same (the format the docs promise other tools).
    EXPECT_TRUE(
        same_bits(read_float_tiff(photos[k].outputs.variance_tiff).pixels, expected.variance));
    EXPECT_EQ(read_png8(photos[k].outputs.preview_png).pixels,
              orientation_preview(expected).pixels);
    EXPECT_EQ(results[k].masked, k == 2);
  }
  EXPECT_FALSE(has_temporaries(out));
}

TEST(OrientationPipeline, ABadInputOrOutputFailsAloneWithoutLeftovers) {
  const fs::path dir = test::fresh_output_dir("orientation_pipeline", "errors");
  const fs::path out = dir / "out";
  make_output_folders(out);
  std::vector<OrientationPhoto> photos(4);
  for (std::size_t k = 0; k < photos.size(); ++k) {
    const std::string stem = "p" + std::to_string(k);
    photos[k].image = dir / (stem + ".png");
    write_png(photos[k].image, synthetic_photo(48, 40, static_cast<unsigned>(k)));
    photos[k].outputs = outputs_in(out, stem);
  }
  // p1 is damaged: its PNG cut in the middle of the image data.
  const std::uintmax_t size = fs::file_size(photos[1].image);
  fs::resize_file(photos[1].image, size / 2);
  // p2's variance cannot be written: its path is taken by a folder with a file inside.
  fs::create_directories(photos[2].outputs.variance_tiff / "x");
  std::vector<std::size_t> order;
  OrientationJobEvents events;
  events.on_photo = [&](std::size_t i, const OrientationPhotoResult&) { order.push_back(i); };
  const auto results =
      within_a_minute([&] { return run_orientation_job(photos, {}, nullptr, events); });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_TRUE(results[0].error.empty()) << results[0].error;
  EXPECT_TRUE(results[3].error.empty()) << results[3].error;
  EXPECT_NE(results[1].error.find(photos[1].image.string()), std::string::npos) << results[1].error;
  EXPECT_NE(results[2].error.find(photos[2].outputs.variance_tiff.string()), std::string::npos)
      << results[2].error;
  for (std::size_t k : {0u, 3u}) {
    EXPECT_TRUE(fs::is_regular_file(photos[k].outputs.orientation_png));
    EXPECT_TRUE(fs::is_regular_file(photos[k].outputs.variance_tiff));
    EXPECT_TRUE(fs::is_regular_file(photos[k].outputs.preview_png));
  }
  // Neither failed photo keeps an output: p2's orientation and preview were removed again.
  for (std::size_t k : {1u, 2u}) {
    EXPECT_FALSE(fs::exists(photos[k].outputs.orientation_png)) << k;
    EXPECT_FALSE(fs::exists(photos[k].outputs.preview_png)) << k;
  }
  EXPECT_FALSE(fs::exists(photos[1].outputs.variance_tiff));
  EXPECT_FALSE(has_temporaries(out));
}

TEST(OrientationPipeline, AFailingReportOrACancelStopsEveryStage) {
  const fs::path dir = test::fresh_output_dir("orientation_pipeline", "stop");
  std::vector<OrientationPhoto> photos(6);
  for (std::size_t k = 0; k < photos.size(); ++k) {
    photos[k].image = dir / ("p" + std::to_string(k) + ".png");
    write_png(photos[k].image, synthetic_photo(64, 48, static_cast<unsigned>(k)));
  }
  // An exception thrown by on_photo comes out of the job once the other stages stopped.
  OrientationJobEvents throwing;
  throwing.on_photo = [](std::size_t i, const OrientationPhotoResult&) {
    if (i == 1) throw std::runtime_error("report failed");
  };
  EXPECT_THROW(within_a_minute([&] { return run_orientation_job(photos, {}, nullptr, throwing); }),
               std::runtime_error);
  // A cancel requested while photo 2 is reported ends the job with JobCancelled.
  JobProgress progress;
  std::size_t reported = 0;
  OrientationJobEvents cancelling;
  cancelling.on_photo = [&](std::size_t i, const OrientationPhotoResult&) {
    ++reported;
    if (i == 2) progress.request_cancel();
  };
  EXPECT_THROW(
      within_a_minute([&] { return run_orientation_job(photos, {}, &progress, cancelling); }),
      JobCancelled);
  EXPECT_LT(reported, photos.size());
  // Cancelled while a map is being computed.
  JobProgress midway;
  OrientationJobEvents at_half;
  at_half.on_progress = [&](std::size_t i, double f) {
    if (i == 3 && f > 0) midway.request_cancel();
  };
  EXPECT_THROW(within_a_minute([&] { return run_orientation_job(photos, {}, &midway, at_half); }),
               JobCancelled);
}

TEST(OrientationPipeline, MapsAreFreedOnceWrittenUnlessKept) {
  const fs::path dir = test::fresh_output_dir("orientation_pipeline", "keep");
  make_output_folders(dir / "out");
  std::vector<OrientationPhoto> photos(3);
  for (std::size_t k = 0; k < photos.size(); ++k) {
    photos[k].image = dir / ("p" + std::to_string(k) + ".png");
    write_png(photos[k].image, synthetic_photo(40, 30, static_cast<unsigned>(k)));
    photos[k].outputs = outputs_in(dir / "out", "p" + std::to_string(k));
    photos[k].outputs.preview_png.clear();  // not written
  }
  OrientationJobOptions options;
  options.keep_maps = false;
  std::vector<int> widths;
  OrientationJobEvents events;
  events.on_photo = [&](std::size_t, const OrientationPhotoResult& r) {
    widths.push_back(r.map.width);
  };
  const auto results = run_orientation_job(photos, options, nullptr, events);
  EXPECT_EQ(widths, (std::vector<int>{40, 40, 40}));  // reported with the map
  for (const auto& r : results) {
    EXPECT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.map.bins.empty());
    EXPECT_GT(r.seconds, 0.0);
  }
  EXPECT_TRUE(fs::is_regular_file(photos[2].outputs.variance_tiff));
  EXPECT_FALSE(fs::exists(dir / "out" / "preview" / "p2.png"));
}

}  // namespace
}  // namespace ss
