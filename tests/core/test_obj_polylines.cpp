#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/obj_polylines.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

namespace fs = std::filesystem;

namespace ss {
namespace {

StrandSetData sample(bool colors) {
  StrandSetData d;
  d.offsets = {0, 4, 5, 7};
  d.positions.resize(7, 3);
  for (int i = 0; i < 7; ++i) d.positions.row(i) << 0.1f * i, 1.0f / (i + 3), -1e-7f * i;
  if (colors) {
    d.colors.resize(7, 3);
    for (int i = 0; i < 7; ++i) d.colors.row(i) << i / 7.0f, 0.3f, 1.0f;
  }
  return d;
}

void expect_error(const std::string& text, std::size_t line, const std::string& fragment) {
  try {
    parse_obj_polylines(text, "x.obj");
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const FileError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("x.obj:" + std::to_string(line) + ":", 0), 0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ObjPolylines, RoundTripByteExact) {
  for (bool colors : {false, true}) {
    const StrandSetData d = sample(colors);
    const std::string text = obj_polylines_text(d, "a.obj");
    const fs::path path = test::output_dir("obj_polylines") / "a.obj";
    write_obj_polylines(path, d);
    const auto bytes = read_file_bytes(path);
    EXPECT_EQ(std::string(bytes.begin(), bytes.end()), text);
    const StrandSetData r = read_obj_polylines(path);
    EXPECT_EQ(r.offsets, d.offsets);
    EXPECT_EQ(r.positions, d.positions);  // shortest float text reads back exactly
    EXPECT_EQ(r.colors, d.colors);
    EXPECT_EQ(obj_polylines_text(r, "b.obj"), text);
  }
}

TEST(ObjPolylines, ReadsIndexFormsAndIgnoresOtherRecords) {
  const std::string text =
      "# comment\no hair\nv 0 0 0\nv 1 0 0 # trailing comment\nv 2 0 0\nvt 0 0\n"
      "vn 0 1 0\nf 1 2 3\nl 1/1 2/1 3/1\nv +3 0 0 1\nl -1 -2\nl 2\n";
  const StrandSetData d = parse_obj_polylines(text, "i.obj");
  EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 3, 5, 6}));
  EXPECT_EQ(d.positions(3, 0), 3.0f);
  EXPECT_EQ(d.positions(4, 0), 2.0f);
  EXPECT_EQ(d.positions(5, 0), 1.0f);
  EXPECT_EQ(d.colors.rows(), 0);
  EXPECT_EQ(parse_obj_polylines("", "e.obj").strand_count(), 0u);
}

TEST(ObjPolylines, AnyLineEnds) {
  for (const std::string end : {"\n", "\r", "\r\n"}) {
    const std::string text = "v 0 0 0" + end + "v 1 0 0" + end + "v 2 0 0" + end + "l 1 2 3" + end;
    const StrandSetData d = parse_obj_polylines(text, "e.obj");
    EXPECT_EQ(d.offsets, (std::vector<std::uint32_t>{0, 3})) << testing::PrintToString(end);
  }
  expect_error("v 0 0 0\rv 1 1 1\rl 1 3\r", 3, "out of range");
}

TEST(ObjPolylines, BadInputNamesTheLine) {
  expect_error("v 0 0 0\nv 1 1 1\nl 1 3\n", 3, "out of range");
  expect_error("v 0 0 0\nl 0\n", 2, "not a vertex index");
  expect_error("v 0 0 0\nl -2\n", 2, "out of range");
  expect_error("v 0 0 0\nv 1 x 1\n", 2, "not a number");
  expect_error("v 0 0 1e-400\n", 1, "'1e-400' is out of range");
  expect_error("v 0 0 0\nl 1\x02\n", 2, "'1\\x02' is not a vertex index");
  expect_error("v 0 0 0\nv 1 nan 1\n", 2, "non-finite");
  expect_error("v 0 0 0\nv 1 inf 1\n", 2, "non-finite");
  expect_error("v 0 0\n", 1, "3 coordinates");
  expect_error("v 0 0 0\nl\n", 2, "needs vertex indices");
  expect_error("v 0 0 0\nv 1 1 1\n", 2, "no l");
}

TEST(ObjPolylines, WriterRejectsInvalidStrands) {
  StrandSetData d = sample(false);
  d.offsets = {0, 4, 4, 7};
  EXPECT_THROW(obj_polylines_text(d, "w.obj"), FileError);
  d.offsets = {0, 4, 9};
  EXPECT_THROW(obj_polylines_text(d, "w.obj"), FileError);
}

}  // namespace
}  // namespace ss
