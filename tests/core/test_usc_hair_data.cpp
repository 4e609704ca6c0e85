#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/usc_hair_data.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>

namespace fs = std::filesystem;

namespace ss {
namespace {

// Strands of 4, 1 (a bald spot) and 2 points.
StrandSetData sample() {
  StrandSetData d;
  d.offsets = {0, 4, 5, 7};
  d.positions.resize(7, 3);
  for (int i = 0; i < 7; ++i) d.positions.row(i) << 0.01f * i, 1.5f - 0.1f * i, 0.003f * i * i;
  return d;
}

std::vector<std::uint8_t> le32(std::initializer_list<std::int32_t> v) {
  std::vector<std::uint8_t> out(4 * v.size());
  std::size_t at = 0;
  for (auto x : v) std::memcpy(out.data() + 4 * at++, &x, 4);
  return out;
}

void expect_error(const std::vector<std::uint8_t>& bytes, int floats,
                  const std::string& fragment = {}) {
  try {
    parse_usc_hair_data(bytes, "x.data", floats);
    ADD_FAILURE() << "no error for " << bytes.size() << " bytes";
  } catch (const FileError& e) {
    EXPECT_TRUE(e.offset().has_value()) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("x.data@", 0), 0u) << e.what();
    if (!fragment.empty()) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

TEST(UscHairData, RoundTripByteExactKeepsBaldSpots) {
  const auto bytes = usc_hair_data_bytes(sample(), "a.data");
  EXPECT_EQ(bytes.size(), 4u + 3 * 4 + 7 * 12);
  const fs::path path = test::output_dir("usc_hair_data") / "a.data";
  write_usc_hair_data(path, sample());
  EXPECT_EQ(read_file_bytes(path), bytes);
  const StrandSetData r = read_usc_hair_data(path);
  EXPECT_EQ(r.offsets, sample().offsets);
  EXPECT_EQ(r.positions, sample().positions);
  EXPECT_EQ(r.strand_size(1), 1u);
  EXPECT_EQ(usc_hair_data_bytes(r, "b.data"), bytes);
}

TEST(UscHairData, Ct2HairBinHasSevenFloatsPerPoint) {
  const auto bytes = usc_hair_data_bytes(sample(), "a.bin", 7);
  EXPECT_EQ(bytes.size(), 4u + 3 * 4 + 7 * 28);
  auto with_extras = bytes;
  const float extra = 42.0f;
  std::memcpy(with_extras.data() + 8 + 12, &extra, 4);  // first ignored value of point 0
  const StrandSetData r = parse_usc_hair_data(with_extras, "a.bin", 7);
  EXPECT_EQ(r.positions, sample().positions);
  const fs::path path = test::output_dir("usc_hair_data") / "a.bin";
  write_ct2hair_bin(path, sample());
  EXPECT_EQ(read_ct2hair_bin(path).positions, sample().positions);
}

TEST(UscHairData, TruncationAtEveryByteIsAnError) {
  for (int floats : {3, 7}) {
    const auto bytes = usc_hair_data_bytes(sample(), "t.data", floats);
    for (std::size_t n = 0; n < bytes.size(); ++n)
      expect_error(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + n), floats);
    auto longer = bytes;
    longer.push_back(1);
    expect_error(longer, floats, "unexpected bytes");
  }
}

TEST(UscHairData, HostileCountsFailWithoutAllocating) {
  expect_error(le32({std::numeric_limits<std::int32_t>::max()}), 3, "strand count");
  expect_error(le32({-1}), 3, "negative");
  expect_error(le32({1, std::numeric_limits<std::int32_t>::max(), 0, 0, 0}), 3, "truncated");
  expect_error(le32({1, 0, 0, 0, 0}), 3, "point count 0");
  expect_error(le32({1, -5, 0, 0, 0}), 3, "point count -5");
  auto nan = le32({1, 1, 0, 0, 0});
  const float q = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 12, &q, 4);
  expect_error(nan, 3, "non-finite");
  EXPECT_EQ(parse_usc_hair_data(le32({0}), "e.data").strand_count(), 0u);
}

TEST(UscHairData, WriterRejectsEmptyStrands) {
  StrandSetData d = sample();
  d.offsets = {0, 4, 4, 7};
  EXPECT_THROW(usc_hair_data_bytes(d, "w.data"), FileError);
}

TEST(UscHairData, ThirdPartySamplesAgree) {
  const fs::path dir = test::thirdparty_dir() / "hairutil-samples";
  if (!fs::exists(dir / "Bangs_100.data")) GTEST_SKIP() << "no samples in " << dir;
  const StrandSetData data = read_usc_hair_data(dir / "Bangs_100.data");
  const StrandSetData bin = read_ct2hair_bin(dir / "Bangs_100.bin");
  EXPECT_EQ(data.strand_count(), 100u);
  EXPECT_EQ(data.point_count(), 1165u);
  EXPECT_EQ(data.offsets, bin.offsets);
  EXPECT_EQ(data.positions, bin.positions);
  EXPECT_EQ(usc_hair_data_bytes(data, "d"), read_file_bytes(dir / "Bangs_100.data"));
}

}  // namespace
}  // namespace ss
