#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/hair_file.hpp"
#include "core/io/strand_file.hpp"
#include "core/io/strand_ply.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fs = std::filesystem;

namespace ss {
namespace {

// 40 strands of 12 points hanging down (-y) from a 10 cm cap at 1.6 m: metres, y up.
StrandSetData head() {
  StrandSetData d = StrandSetData::uniform(40, 12);
  for (int s = 0; s < 40; ++s) {
    const float a = 0.157f * s;
    const Eigen::Vector3f root(0.1f * std::cos(a), 1.6f + 0.02f * std::sin(3.0f * a),
                               0.1f * std::sin(a));
    for (int i = 0; i < 12; ++i)
      d.positions.row(12 * s + i) =
          (root + Eigen::Vector3f(0.01f * i, -0.025f * i, 0.002f * i)).transpose();
  }
  return d;
}

// y-up to z-up, the inverse of the documented (x, y, z) -> (x, z, -y).
PointMatrix to_z_up(const PointMatrix& p) {
  PointMatrix q(p.rows(), 3);
  q.col(0) = p.col(0);
  q.col(1) = -p.col(2);
  q.col(2) = p.col(1);
  return q;
}

fs::path out(const std::string& name) {
  return test::output_dir("strand_file") / name;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(StrandFile, EveryFormatRoundTripsWithoutConversion) {
  StrandSetData d = head();
  for (const char* ext : {".hair", ".data", ".bin", ".ply", ".obj", ".PLY"}) {
    const fs::path path = out(std::string("round") + ext);
    write_strands(path, d);
    std::string note;
    const StrandSetData r = read_strands(path, {}, &note);
    EXPECT_EQ(r.offsets, d.offsets) << ext;
    EXPECT_EQ(r.positions, d.positions) << ext;
    EXPECT_TRUE(contains(note, "metres")) << ext << ": " << note;
    EXPECT_TRUE(contains(note, "up axis: y")) << ext << ": " << note;
  }
  const StrandSetData r = read_strands(out("round.hair"), {});
  EXPECT_EQ(hair_from_strands(r, kStrandStudioHairInfo).info_text(), kStrandStudioHairInfo);
}

TEST(StrandFile, GuessesCentimetresAndMillimetres) {
  StrandSetData d = head();
  d.positions *= 100.0f;
  write_strands(out("cm.data"), d);
  std::string note;
  StrandSetData r = read_strands(out("cm.data"), {}, &note);
  EXPECT_TRUE(contains(note, "centimetres")) << note;
  EXPECT_TRUE(contains(note, "0.01")) << note;
  EXPECT_TRUE(r.positions.isApprox(head().positions, 1e-6f));

  d.positions *= 10.0f;
  write_strands(out("mm.obj"), d);
  r = read_strands(out("mm.obj"), {}, &note);
  EXPECT_TRUE(contains(note, "millimetres")) << note;
  EXPECT_TRUE(r.positions.isApprox(head().positions, 1e-6f));
}

TEST(StrandFile, GuessesZUpFromStrandDirection) {
  StrandSetData d = head();
  d.positions = to_z_up(d.positions);
  write_strands(out("zup.ply"), d);
  std::string note;
  const StrandSetData r = read_strands(out("zup.ply"), {}, &note);
  EXPECT_TRUE(contains(note, "up axis: z")) << note;
  EXPECT_TRUE(contains(note, "rotated to y up")) << note;
  EXPECT_TRUE(r.positions.isApprox(head().positions, 1e-6f));
}

TEST(StrandFile, ForeignHairIsCentimetresZUp) {
  StrandSetData d = head();
  d.positions = to_z_up(d.positions) * 100.0f;
  d.thickness = Eigen::VectorXf::Constant(static_cast<Eigen::Index>(d.point_count()), 0.004f);
  write_hair_file(out("foreign.hair"), hair_from_strands(d, "someone else's hair"));
  std::string note;
  const StrandSetData r = read_strands(out("foreign.hair"), {}, &note);
  EXPECT_TRUE(contains(note, "centimetres")) << note;
  EXPECT_TRUE(contains(note, ".hair convention")) << note;
  EXPECT_TRUE(r.positions.isApprox(head().positions, 1e-6f));
  EXPECT_NEAR(r.thickness[3], 0.00004f, 1e-10f);
}

TEST(StrandFile, GivenOptionsAreNotGuessed) {
  StrandSetData d = head();
  write_strands(out("given.data"), d);
  std::string note = "stale";
  StrandImportOptions o;
  o.scale = 2.0f;
  o.up = 'z';
  const StrandSetData r = read_strands(out("given.data"), o, &note);
  EXPECT_EQ(note, "");
  PointMatrix expected = 2.0f * d.positions;
  for (Eigen::Index i = 0; i < expected.rows(); ++i) {
    const float y = expected(i, 1);
    expected(i, 1) = expected(i, 2);
    expected(i, 2) = -y;
  }
  EXPECT_TRUE(r.positions.isApprox(expected, 1e-6f));

  o = {};
  o.scale = 1.0f;
  read_strands(out("given.data"), o, &note);
  EXPECT_FALSE(contains(note, "units")) << note;
  EXPECT_TRUE(contains(note, "up axis: y")) << note;
}

TEST(StrandFile, ErrorsNameTheFile) {
  write_strands(out("e.data"), head());
  StrandImportOptions bad;
  bad.scale = -1.0f;
  EXPECT_THROW(read_strands(out("e.data"), bad), FileError);
  bad = {};
  bad.up = 'x';
  EXPECT_THROW(read_strands(out("e.data"), bad), FileError);
  try {
    read_strands(out("e.abc"), {});
    FAIL();
  } catch (const FileError& e) {
    EXPECT_TRUE(contains(e.what(), "e.abc")) << e.what();
  }
  EXPECT_THROW(write_strands(out("e.abc"), head()), FileError);
  EXPECT_FALSE(is_strand_file("e.abc"));
  EXPECT_FALSE(is_strand_file("hair"));
  EXPECT_TRUE(is_strand_file("dir.x/E.Hair"));
  EXPECT_THROW(read_strands(out("missing.ply"), {}), FileError);
}

TEST(StrandFile, FailedWriteLeavesTheTargetAlone) {
  const fs::path path = test::output_dir("strand_file_keep") / "keep.ply";
  write_strands(path, head());
  const auto before = read_file_bytes(path);
  StrandSetData broken = head();
  broken.offsets.back() = 7;  // does not match the point count
  EXPECT_THROW(write_strands(path, broken), FileError);
  StrandSetData empty_strand = head();
  empty_strand.offsets[1] = 0;
  EXPECT_THROW(write_strands(path, empty_strand), FileError);
  EXPECT_EQ(read_file_bytes(path), before);
  for (const auto& entry : fs::directory_iterator(path.parent_path()))
    EXPECT_FALSE(is_atomic_temporary_name(entry.path().filename().string())) << entry.path();
}

TEST(StrandFile, ThirdPartySamplesDescribeTheSameStrands) {
  const fs::path dir = test::thirdparty_dir() / "hairutil-samples";
  if (!fs::exists(dir / "Bangs_100.hair")) GTEST_SKIP() << "no samples in " << dir;
  const char* names[] = {"Bangs_100.hair", "Bangs_100.data", "Bangs_100.bin", "Bangs_100_ascii.ply",
                         "Bangs_100_binary.ply"};
  // The samples are millimetres. With the scale and axis given, all five agree directly.
  StrandImportOptions given;
  given.scale = 0.001f;
  given.up = 'y';
  const StrandSetData ref = read_strands(dir / names[1], given);
  EXPECT_EQ(ref.strand_count(), 100u);
  EXPECT_EQ(ref.point_count(), 1165u);
  for (const char* n : names) {
    const StrandSetData d = read_strands(dir / n, given);
    EXPECT_EQ(d.offsets, ref.offsets) << n;
    EXPECT_LT((d.positions - ref.positions).cwiseAbs().maxCoeff(), 1e-4f) << n;
  }
  // Guessed: every file is found to be millimetres; .hair is taken as z up, the others keep y
  // (the bangs point mostly along -x), so .hair equals the others after the documented rotation.
  std::string note;
  const StrandSetData guessed_data = read_strands(dir / names[1], {}, &note);
  EXPECT_TRUE(contains(note, "millimetres")) << note;
  EXPECT_TRUE(contains(note, "up axis: y")) << note;
  EXPECT_LT((guessed_data.positions - ref.positions).cwiseAbs().maxCoeff(), 1e-4f);
  StrandSetData rotated = ref;
  rotate_z_up_to_y_up(rotated);
  const StrandSetData guessed_hair = read_strands(dir / names[0], {}, &note);
  EXPECT_TRUE(contains(note, "millimetres")) << note;
  EXPECT_TRUE(contains(note, "up axis: z")) << note;
  EXPECT_LT((guessed_hair.positions - rotated.positions).cwiseAbs().maxCoeff(), 1e-4f);
  for (const char* n : {names[2], names[3], names[4]}) {
    const StrandSetData d = read_strands(dir / n, {}, &note);
    EXPECT_LT((d.positions - ref.positions).cwiseAbs().maxCoeff(), 1e-4f) << n;
  }
  const StrandSetData curly = read_strands(dir / "Curly_100.ply", {}, &note);
  EXPECT_EQ(curly.strand_count(), 100u);
  EXPECT_FALSE(note.empty());
}

}  // namespace
}  // namespace ss
