#include "core/io/file_error.hpp"
#include "core/io/ply_reader.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

namespace ss {
namespace {

std::vector<std::uint8_t> bytes_of(const std::string& s) {
  return std::vector<std::uint8_t>(s.begin(), s.end());
}

// The message of the FileError that reading `text`'s header throws, "" when none.
std::string header_error(const std::string& text) {
  const std::vector<std::uint8_t> b = bytes_of(text);
  try {
    read_ply_header(b, "t.ply");
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(PlyReader, HeaderListsElementsAndProperties) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made by hand\nelement vertex 2\nproperty float x\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\n"
      "end_header\n1.5 7\n-2 255\n3 0 1 1\n";
  const std::vector<std::uint8_t> b = bytes_of(text);
  const PlyHeader h = read_ply_header(b, "t.ply");
  EXPECT_TRUE(h.ascii);
  EXPECT_EQ(h.lines, 9u);
  EXPECT_EQ(h.body_offset, text.find("1.5"));
  ASSERT_EQ(h.elements.size(), 2u);
  EXPECT_EQ(h.elements[0].name, "vertex");
  EXPECT_EQ(h.elements[0].count, 2u);
  EXPECT_EQ(h.elements[0].line, 4u);
  EXPECT_EQ(h.elements[0].find("red"), 1);
  EXPECT_EQ(h.elements[0].find("y"), -1);
  const PlyProperty& list = h.elements[1].props[0];
  EXPECT_TRUE(list.list);
  EXPECT_EQ(list.count_type, PlyType::U8);
  EXPECT_EQ(list.type, PlyType::I32);
  EXPECT_EQ(h.elements[1].find("vertex_indices"), -1);  // lists are not scalar properties

  PlyBody body(b, h, "t.ply");
  EXPECT_EQ(body.value(PlyType::F32), 1.5);
  EXPECT_EQ(body.value(PlyType::U8), 7);
  EXPECT_EQ(body.value(PlyType::F32), -2);
  EXPECT_EQ(body.value(PlyType::U8), 255);
  EXPECT_EQ(body.mark().line, 12u);
  for (double expected : {3, 0, 1, 1}) EXPECT_EQ(body.value(PlyType::I32), expected);
  EXPECT_TRUE(body.at_end());
}

TEST(PlyReader, BinaryValuesOfEveryType) {
  std::string text =
      "ply\nformat binary_little_endian 1.0\nelement v 1\nproperty char a\nproperty uchar b\n"
      "property short c\nproperty ushort d\nproperty int e\nproperty uint f\nproperty float g\n"
      "property double h\nend_header\n";
  const auto put = [&](const auto v) {
    char raw[sizeof(v)];
    std::memcpy(raw, &v, sizeof(v));
    text.append(raw, sizeof(v));
  };
  put(std::int8_t{-5});
  put(std::uint8_t{250});
  put(std::int16_t{-30000});
  put(std::uint16_t{60000});
  put(std::int32_t{-2000000000});
  put(std::uint32_t{4000000000u});
  put(0.25f);
  put(-1e300);
  const std::vector<std::uint8_t> b = bytes_of(text);
  const PlyHeader h = read_ply_header(b, "t.ply");
  EXPECT_FALSE(h.ascii);
  PlyBody body(b, h, "t.ply");
  const PlyType types[] = {PlyType::I8,  PlyType::U8,  PlyType::I16, PlyType::U16,
                           PlyType::I32, PlyType::U32, PlyType::F32, PlyType::F64};
  const double expected[] = {-5, 250, -30000, 60000, -2000000000.0, 4000000000.0, 0.25, -1e300};
  for (int k = 0; k < 8; ++k) EXPECT_EQ(body.value(types[k]), expected[k]) << k;
  EXPECT_TRUE(body.at_end());
  try {
    body.value(PlyType::U8);
    ADD_FAILURE() << "read past the end";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("t.ply@" + std::to_string(b.size())), std::string::npos)
        << e.what();
  }
}

TEST(PlyReader, AsciiValuesAreCheckedAgainstTheirType) {
  const std::string head = "ply\nformat ascii 1.0\nelement v 1\nproperty uchar a\nend_header\n";
  const auto error_of = [&](const std::string& body, PlyType t) -> std::string {
    const std::vector<std::uint8_t> b = bytes_of(head + body);
    PlyBody in(b, read_ply_header(b, "t.ply"), "t.ply");
    try {
      in.value(t);
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error_of("256\n", PlyType::U8), "t.ply:6: integer '256' is out of range of uchar");
  EXPECT_NE(error_of("-1\n", PlyType::U32).find("out of range"), std::string::npos);
  EXPECT_NE(error_of("1.5\n", PlyType::I32).find("not an integer"), std::string::npos);
  EXPECT_NE(error_of("x\n", PlyType::F64).find("not a number"), std::string::npos);
  EXPECT_NE(error_of("\n\n", PlyType::F32).find("ends before the last value"), std::string::npos);
  EXPECT_EQ(error_of("+7\n", PlyType::U8), "");
  // Numbers beyond the type are out of range, not "not a number".
  EXPECT_EQ(error_of("1e-400\n", PlyType::F64), "t.ply:6: '1e-400' is out of range");
  EXPECT_EQ(error_of("1e999\n", PlyType::F32), "t.ply:6: '1e999' is out of range");
  // Tokens are quoted short and printable.
  EXPECT_EQ(error_of(std::string(300, '9') + "x\n", PlyType::F64),
            "t.ply:6: '" + std::string(40, '9') + "...' (301 bytes) is not a number");
  EXPECT_EQ(error_of("1\x01\x7f\n", PlyType::F32), "t.ply:6: '1\\x01\\x7f' is not a number");
  EXPECT_EQ(error_of("1\x01\n", PlyType::I32), "t.ply:6: '1\\x01' is not an integer");
}

TEST(PlyReader, HeadersAndAsciiBodiesWithAnyLineEnds) {
  // A header of lone CRs ends at end_header's CR even when the binary body starts with an LF byte.
  std::string text =
      "ply\rformat binary_little_endian 1.0\relement v 1\rproperty uchar a\r"
      "property uchar b\rend_header\r";
  const std::size_t body = text.size();
  text += "\n\x07";
  std::vector<std::uint8_t> b = bytes_of(text);
  const PlyHeader h = read_ply_header(b, "t.ply");
  EXPECT_EQ(h.body_offset, body);
  ASSERT_EQ(h.elements.size(), 1u);
  EXPECT_EQ(h.elements[0].props.size(), 2u);
  PlyBody bin(b, h, "t.ply");
  EXPECT_EQ(bin.value(PlyType::U8), 10);
  EXPECT_EQ(bin.value(PlyType::U8), 7);
  // CRLF: the body starts after the LF.
  text =
      "ply\r\nformat binary_little_endian 1.0\r\nelement v 1\r\nproperty uchar a\r\n"
      "end_header\r\n\x05";
  b = bytes_of(text);
  EXPECT_EQ(read_ply_header(b, "t.ply").body_offset, text.size() - 1);
  // ASCII lines ended by lone CRs are counted as lines in messages.
  text = "ply\rformat ascii 1.0\relement v 2\rproperty uchar a\rend_header\r1\r256\r";
  b = bytes_of(text);
  PlyBody ascii(b, read_ply_header(b, "t.ply"), "t.ply");
  EXPECT_EQ(ascii.value(PlyType::U8), 1);
  try {
    ascii.value(PlyType::U8);
    ADD_FAILURE() << "256 read as a uchar";
  } catch (const FileError& e) {
    EXPECT_EQ(e.line(), 7u) << e.what();
  }
}

TEST(PlyReader, ListsAreSkippedOrBoundedByTheRestOfTheFile) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement f 1\nproperty list char int i\nproperty uchar k\n"
      "end_header\n";
  const auto body_of = [&](const std::string& body, std::vector<std::uint8_t>* b) {
    *b = bytes_of(head + body);
    return PlyBody(*b, read_ply_header(*b, "t.ply"), "t.ply");
  };
  std::vector<std::uint8_t> b;
  PlyBody in = body_of("3 10 20 30 5\n", &b);
  const PlyHeader h = read_ply_header(b, "t.ply");
  in.skip(h.elements[0].props[0]);
  EXPECT_EQ(in.value(PlyType::U8), 5);
  PlyBody again = body_of("3 10 20 30 5\n", &b);
  EXPECT_EQ(again.list_length(h.elements[0].props[0]), 3u);
  EXPECT_EQ(again.value(PlyType::I32), 10);
  const auto error_of = [&](const std::string& body) -> std::string {
    PlyBody bad = body_of(body, &b);
    try {
      bad.skip(h.elements[0].props[0]);
    } catch (const FileError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("9 1 2\n").find("t.ply:7: truncated: list longer than the rest of the file"),
            std::string::npos);
  EXPECT_NE(error_of("-2 1 2\n").find("negative list length"), std::string::npos);
}

TEST(PlyReader, BadHeadersNameTheLine) {
  EXPECT_NE(header_error("plx\n").find("t.ply:1: not a PLY file"), std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\n").find("t.ply:3: truncated header"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat binary_big_endian 1.0\nend_header\n")
                .find("t.ply:2: unsupported PLY format 'binary_big_endian'"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nend_header\n").find("no format line"), std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nproperty float x\nend_header\n")
                .find("t.ply:3: property before any element"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nelement v -1\nend_header\n")
                .find("t.ply:3: malformed element line"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nelement v 0\nproperty float128 x\nend_header\n")
                .find("t.ply:4: malformed property line"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nelement v 0\n"
                         "property list float int i\nend_header\n")
                .find("malformed property line"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nsurprise\nend_header\n")
                .find("t.ply:3: unknown header line 'surprise'"),
            std::string::npos);
}

TEST(PlyReader, CountsMustFitTheBody) {
  // Four binary floats need 16 bytes: 15 are refused, 16 accepted.
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement v 4\nproperty float x\nend_header\n";
  EXPECT_NE(header_error(head + std::string(15, '\0'))
                .find("t.ply:3: element 'v' count 4 does not fit in the 15 bytes"),
            std::string::npos);
  EXPECT_EQ(header_error(head + std::string(16, '\0')), "");
  // Two elements share the body.
  EXPECT_NE(header_error("ply\nformat binary_little_endian 1.0\nelement a 2\nproperty uchar x\n"
                         "element b 2\nproperty uchar y\nend_header\nabc")
                .find("element 'b'"),
            std::string::npos);
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nelement v 1\nend_header\n1\n")
                .find("element 'v' has no properties"),
            std::string::npos);
  // A count far beyond any file is refused before anything is allocated.
  EXPECT_NE(header_error("ply\nformat ascii 1.0\nelement v 18446744073709551615\n"
                         "property float x\nend_header\n")
                .find("does not fit"),
            std::string::npos);
}

}  // namespace
}  // namespace ss
