#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/hair_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

namespace fs = std::filesystem;

namespace ss {
namespace {

// Three strands of 3, 1 and 4 points with every optional array and non-default header values.
HairFile full_hair() {
  HairFile h;
  h.hair_count = 3;
  h.segments = {2, 0, 3};
  h.points.resize(8, 3);
  for (int i = 0; i < 8; ++i) h.points.row(i) << 0.5f * i, 10.0f - i, -0.25f * i * i;
  h.thickness = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f};
  h.transparency = {0, 0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f};
  h.colors.resize(8, 3);
  for (int i = 0; i < 8; ++i) h.colors.row(i) << i / 8.0f, 0.5f, 1.0f - i / 8.0f;
  h.default_segments = 7;
  h.default_thickness = 0.05f;
  h.default_transparency = 0.25f;
  h.default_color = Eigen::Vector3f(0.1f, 0.2f, 0.3f);
  h.set_info_text("test hair, all arrays");
  return h;
}

void put_u32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  std::memcpy(b.data() + at, &v, 4);
}

void expect_error(const std::vector<std::uint8_t>& bytes, const std::string& fragment = {}) {
  try {
    parse_hair_file(bytes, "x.hair");
    ADD_FAILURE() << "no error for " << bytes.size() << " bytes";
  } catch (const FileError& e) {
    EXPECT_TRUE(e.offset().has_value()) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("x.hair@", 0), 0u) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(HairFile, AllArraysRoundTripByteExact) {
  const HairFile h = full_hair();
  const auto bytes = hair_file_bytes(h, "a.hair");
  EXPECT_EQ(bytes.size(), 128u + 2 * 3 + 8 * (12 + 4 + 4 + 12));
  EXPECT_EQ(std::memcmp(bytes.data(), "HAIR", 4), 0);
  std::uint32_t bits = 0;
  std::memcpy(&bits, bytes.data() + 12, 4);
  EXPECT_EQ(bits, 31u);

  const fs::path path = test::output_dir("hair_file") / "all_arrays.hair";
  write_hair_file(path, h);
  EXPECT_EQ(read_file_bytes(path), bytes);
  const HairFile r = read_hair_file(path);
  EXPECT_EQ(r.hair_count, 3u);
  EXPECT_EQ(r.segments, h.segments);
  EXPECT_EQ(r.points, h.points);
  EXPECT_EQ(r.thickness, h.thickness);
  EXPECT_EQ(r.transparency, h.transparency);
  EXPECT_EQ(r.colors, h.colors);
  EXPECT_EQ(r.default_segments, 7u);
  EXPECT_EQ(r.default_thickness, 0.05f);
  EXPECT_EQ(r.default_transparency, 0.25f);
  EXPECT_EQ(r.default_color, h.default_color);
  EXPECT_EQ(r.info_text(), "test hair, all arrays");
  EXPECT_EQ(hair_file_bytes(r, "b.hair"), bytes);
}

TEST(HairFile, DefaultsStandInForMissingArrays) {
  HairFile h;
  h.hair_count = 2;
  h.default_segments = 2;
  h.points = PointMatrix::Random(6, 3);
  const auto bytes = hair_file_bytes(h, "d.hair");
  EXPECT_EQ(bytes.size(), 128u + 6 * 12);
  const HairFile r = parse_hair_file(bytes, "d.hair");
  EXPECT_TRUE(r.segments.empty());
  EXPECT_TRUE(r.thickness.empty());
  EXPECT_EQ(r.colors.rows(), 0);
  StrandSetData d = hair_to_strands(r);
  EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 3, 6}));
  EXPECT_EQ(d.colors.rows(), 0);  // white default: no colours
  EXPECT_EQ(d.thickness.size(), 0);
  EXPECT_EQ(d.validate(), "");

  h.default_color = Eigen::Vector3f(0.5f, 0.25f, 0.0f);
  h.default_thickness = 0.2f;
  d = hair_to_strands(parse_hair_file(hair_file_bytes(h, "d.hair"), "d.hair"));
  ASSERT_EQ(d.colors.rows(), 6);
  EXPECT_EQ(d.colors.row(4), Eigen::RowVector3f(0.5f, 0.25f, 0.0f));
  ASSERT_EQ(d.thickness.size(), 6);
  EXPECT_FLOAT_EQ(d.thickness[5], 0.1f);  // half the diameter
}

TEST(HairFile, StrandsConversionKeepsArrays) {
  const StrandSetData d = hair_to_strands(full_hair());
  EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 3, 4, 8}));
  EXPECT_EQ(d.strand_size(1), 1u);
  EXPECT_FLOAT_EQ(d.thickness[2], 0.15f);
  const HairFile back = hair_from_strands(d, "info");
  EXPECT_EQ(back.segments, (std::vector<std::uint16_t>{2, 0, 3}));
  EXPECT_EQ(back.thickness, full_hair().thickness);
  EXPECT_EQ(back.colors, full_hair().colors);
  EXPECT_EQ(back.info_text(), "info");

  StrandSetData empty_strand = StrandSetData::uniform(2, 3);
  empty_strand.offsets = {0, 0, 6};
  EXPECT_THROW(hair_from_strands(empty_strand), std::invalid_argument);
  StrandSetData too_long = StrandSetData::uniform(1, 65537);
  EXPECT_THROW(hair_from_strands(too_long), std::invalid_argument);
}

TEST(HairFile, TruncationAtEveryByteIsAnError) {
  const auto bytes = hair_file_bytes(full_hair(), "t.hair");
  for (std::size_t n = 0; n < bytes.size(); ++n)
    expect_error(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + n));
  auto longer = bytes;
  longer.push_back(0);
  expect_error(longer, "unexpected bytes");
}

TEST(HairFile, HostileHeadersFailWithoutAllocating) {
  std::vector<std::uint8_t> b(128, 0);
  std::memcpy(b.data(), "HAIR", 4);
  put_u32(b, 4, 0xffffffffu);
  put_u32(b, 8, 0xffffffffu);
  put_u32(b, 12, 31);
  expect_error(b, "truncated");
  put_u32(b, 4, 5);
  put_u32(b, 8, 2);
  expect_error(b, "exceeds point count");
  put_u32(b, 12, 2 | 64);
  expect_error(b, "unknown array bits");
  put_u32(b, 12, 1);
  expect_error(b, "no point array");
  std::memcpy(b.data(), "HAIX", 4);
  expect_error(b, "signature");
}

TEST(HairFile, InconsistentContentIsAnError) {
  auto bytes = hair_file_bytes(full_hair(), "c.hair");
  auto bad = bytes;
  bad[128] = 3;  // first strand 4 points: the counts no longer add up
  expect_error(bad, "segment counts");
  bad = bytes;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(bad.data() + 128 + 6 + 4 * 5, &nan, 4);
  expect_error(bad, "non-finite point");
  bad = bytes;
  const float inf = std::numeric_limits<float>::infinity();
  std::memcpy(bad.data() + bytes.size() - 4, &inf, 4);
  expect_error(bad, "non-finite colour");

  HairFile h;
  h.hair_count = 2;
  h.default_segments = 3;
  h.points = PointMatrix::Zero(6, 3);
  EXPECT_THROW(hair_file_bytes(h, "w.hair"), FileError);
}

TEST(HairFile, MissingFileNamesIt) {
  try {
    read_hair_file("/nonexistent/dir/none.hair");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("none.hair"), std::string::npos);
  }
}

TEST(HairFile, ReadsThirdPartySample) {
  const fs::path path = test::thirdparty_dir() / "hairutil-samples" / "Bangs_100.hair";
  if (!fs::exists(path)) GTEST_SKIP() << "no " << path;
  const HairFile h = read_hair_file(path);
  EXPECT_EQ(h.hair_count, 100u);
  EXPECT_EQ(h.point_count(), 1165u);
  EXPECT_EQ(h.segments.size(), 100u);
  const StrandSetData d = hair_to_strands(h);
  EXPECT_EQ(d.validate(), "");
  EXPECT_EQ(d.segment_count(), 1065u);
  EXPECT_EQ(hair_file_bytes(h, path), read_file_bytes(path));
}

}  // namespace
}  // namespace ss
