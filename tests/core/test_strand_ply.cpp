#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/strand_ply.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <limits>
#include <string>

namespace fs = std::filesystem;

namespace ss {
namespace {

// Strands of 3, 1 and 5 points, with colours in k/255 steps.
StrandSetData sample(bool colors, bool thickness) {
  StrandSetData d;
  d.offsets = {0, 3, 4, 9};
  d.positions.resize(9, 3);
  for (int i = 0; i < 9; ++i) d.positions.row(i) << 0.1f * i, 1.7f - 0.05f * i, -0.02f * i;
  if (colors) {
    d.colors.resize(9, 3);
    for (int i = 0; i < 9; ++i) d.colors.row(i) << i / 255.0f, (100 + i) / 255.0f, 1.0f;
  }
  if (thickness) d.thickness = Eigen::VectorXf::LinSpaced(9, 1e-5f, 5e-5f);
  return d;
}

std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

FileError parse_error(const std::vector<std::uint8_t>& bytes) {
  try {
    parse_strand_ply(bytes, "x.ply");
  } catch (const FileError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << bytes.size() << " bytes";
  return FileError("x.ply", "none");
}

void expect_error(const std::string& text, const std::string& fragment) {
  const FileError e = parse_error(bytes_of(text));
  EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("x.ply", 0), 0u) << e.what();
  EXPECT_TRUE(e.offset() || e.line()) << e.what();
}

const std::string kAsciiC =
    "ply\nformat ascii 1.0\ncomment dialect c\nelement vertex 5\nproperty float x\n"
    "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
    "property uchar blue\nelement strand 2\nproperty ushort nsegs\nelement edge 3\n"
    "property int vertex1\nproperty int vertex2\nend_header\n";
const std::string kAsciiVertices =
    "0 0 0 255 0 0\n0 -1 0 255 0 0\n0 -2 0 255 0 0\n1 0 0 0 0 255\n1 -1.5 0.5 0 0 255\n";

TEST(StrandPly, DialectCRoundTripByteExact) {
  for (bool colors : {false, true})
    for (bool thickness : {false, true}) {
      const StrandSetData d = sample(colors, thickness);
      const auto bytes = strand_ply_bytes(d, "a.ply");
      const fs::path path = test::output_dir("strand_ply") / "a.ply";
      write_strand_ply(path, d);
      EXPECT_EQ(read_file_bytes(path), bytes);
      const StrandSetData r = read_strand_ply(path);
      EXPECT_EQ(r.offsets, d.offsets);
      EXPECT_EQ(r.positions, d.positions);
      EXPECT_EQ(r.colors.rows(), colors ? 9 : 0);
      if (colors) {
        EXPECT_TRUE(r.colors.isApprox(d.colors, 1e-6f));
      }
      EXPECT_EQ(r.thickness, d.thickness);
      EXPECT_EQ(strand_ply_bytes(r, "b.ply"), bytes);
    }
}

TEST(StrandPly, ReadsAsciiDialectC) {
  const StrandSetData d =
      parse_strand_ply(bytes_of(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n3 4\n"), "c.ply");
  EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 3, 5}));
  EXPECT_EQ(d.positions.row(4), Eigen::RowVector3f(1, -1.5f, 0.5f));
  EXPECT_EQ(d.colors.row(3), Eigen::RowVector3f(0, 0, 1));
  // Edge direction does not matter.
  EXPECT_NO_THROW(
      parse_strand_ply(bytes_of(kAsciiC + kAsciiVertices + "2\n1\n1 0\n2 1\n4 3\n"), "c.ply"));
}

TEST(StrandPly, EdgesMustBeTheStrandChains) {
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 2\n1 2\n3 4\n", "not consecutive");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n2 3\n", "next strand");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n0 1\n3 4\n", "repeats");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n4 5\n", "out of range");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n-1 0\n", "out of range");
  expect_error(kAsciiC + kAsciiVertices + "2\n2\n0 1\n1 2\n3 4\n", "segment counts");
  expect_error(kAsciiC + kAsciiVertices + "1\n1\n0 1\n1 2\n3 4\n", "segment counts");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n", "truncated");
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 2\n3 4\n5\n", "unexpected data");
  const FileError e = parse_error(bytes_of(kAsciiC + "0 0 0 1 1 1\n0 nan 0 1 1 1\n" +
                                           kAsciiVertices.substr(29) + "2\n1\n0 1\n1 2\n3 4\n"));
  EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), 18u);
  expect_error(kAsciiC + kAsciiVertices + "2\n1\n0 1\n1 x\n3 4\n", "not an integer");
}

TEST(StrandPly, DialectAConsecutiveRunsOfOneHundred) {
  std::string text =
      "ply\nformat ascii 1.0\nelement vertex 200\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      "property uchar alpha\nend_header\n";
  for (int i = 0; i < 200; ++i)
    text += std::to_string(i % 100) + " " + std::to_string(i / 100) + " 0.5 10 20 30 255\n";
  const StrandSetData d = parse_strand_ply(bytes_of(text), "a.ply");
  EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 100, 200}));
  EXPECT_EQ(d.positions.row(150), Eigen::RowVector3f(50, 1, 0.5f));
  EXPECT_FLOAT_EQ(d.colors(7, 1), 20 / 255.0f);

  const std::string odd =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n0 0 0\n1 1 1\n2 2 2\n";
  expect_error(odd, "not a multiple of 100");
}

TEST(StrandPly, DialectBBinaryWithNormals) {
  std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 100\nproperty float x\n"
      "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::vector<std::uint8_t> b = bytes_of(header);
  for (int i = 0; i < 100; ++i) {
    const float v[6] = {0.0f, 1.0f - 0.01f * i, 0.001f * i, 0, 0, 1};
    const auto* p = reinterpret_cast<const std::uint8_t*>(v);
    b.insert(b.end(), p, p + sizeof v);
  }
  b.push_back(3);
  for (std::int32_t k = 0; k < 3; ++k) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(&k);
    b.insert(b.end(), p, p + 4);
  }
  const StrandSetData d = parse_strand_ply(b, "b.ply");
  EXPECT_EQ(d.strand_count(), 1u);
  EXPECT_FLOAT_EQ(d.positions(99, 1), 1.0f - 0.01f * 99);
  EXPECT_EQ(d.colors.rows(), 0);
  for (std::size_t n = header.size(); n < b.size(); ++n) {
    const FileError e = parse_error(std::vector<std::uint8_t>(b.begin(), b.begin() + n));
    EXPECT_TRUE(e.offset() || e.line()) << e.what();
  }
}

TEST(StrandPly, BinaryTruncationAtEveryByteIsAnError) {
  const auto bytes = strand_ply_bytes(sample(true, true), "t.ply");
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const FileError e = parse_error(std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + n));
    EXPECT_EQ(std::string(e.what()).rfind("x.ply", 0), 0u);
  }
}

TEST(StrandPly, HostileHeadersFailWithoutAllocating) {
  expect_error(
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n0123456789",
      "does not fit");
  expect_error(
      "ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\n"
      "property float y\nproperty float z\nend_header\n0 0 0\n",
      "does not fit");
  expect_error(
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n" +
          std::string(12, '\0') + std::string("\xff\xff\xff\x7f", 4),
      "list longer");
  expect_error("ply\nformat binary_big_endian 1.0\nend_header\n", "unsupported PLY format");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no end_header");
  expect_error("plx\n", "not a PLY file");
  expect_error(
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 "
      "0\n",
      "lacks x, y or z");
  expect_error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
               "malformed property");
}

TEST(StrandPly, ThirdPartySamplesAgree) {
  const fs::path dir = test::thirdparty_dir() / "hairutil-samples";
  if (!fs::exists(dir / "Bangs_100_ascii.ply")) GTEST_SKIP() << "no samples in " << dir;
  const StrandSetData a = read_strand_ply(dir / "Bangs_100_ascii.ply");
  const StrandSetData b = read_strand_ply(dir / "Bangs_100_binary.ply");
  EXPECT_EQ(a.strand_count(), 100u);
  EXPECT_EQ(a.point_count(), 1165u);
  EXPECT_EQ(a.offsets, b.offsets);
  EXPECT_TRUE(a.positions.isApprox(b.positions, 1e-6f));
  // The two files were written with different random strand colours.
  EXPECT_EQ(a.colors.rows(), 1165);
  EXPECT_EQ(b.colors.rows(), 1165);
  const StrandSetData curly = read_strand_ply(dir / "Curly_100.ply");
  EXPECT_EQ(curly.strand_count(), 100u);
  EXPECT_EQ(curly.point_count(), 2528u);
  EXPECT_EQ(curly.validate(), "");
}

}  // namespace
}  // namespace ss
