// nlohmann::json's failures in the studio's words: parse errors with their line (LF, CRLF and
// lone CR ends counted alike), and errors of reading a parsed document without nlohmann's tag.
#include "core/io/json_error.hpp"

#include "core/io/file_error.hpp"

#include <gtest/gtest.h>

namespace ss {
namespace {

std::string parse_error_of(std::string_view text) {
  try {
    (void)parse_json_text("t.json", text);
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(JsonError, ParseErrorsNameTheLineWhateverItsEnd) {
  EXPECT_EQ(parse_error_of("{\n\"a\": 1,\n]"), "t.json:3: not valid JSON at byte 10");
  EXPECT_EQ(parse_error_of("{\r\n\"a\": 1,\r\n]"), "t.json:3: not valid JSON at byte 12");
  EXPECT_EQ(parse_error_of("{\r\"a\": 1,\r]"), "t.json:3: not valid JSON at byte 10");
  EXPECT_EQ(parse_error_of("{\"fx\": 1e999}"), "t.json: a number is out of range ('1e999')");
  EXPECT_EQ(parse_error_of("{\"a\": "),
            "t.json:1: not valid JSON: the text ends before the JSON does (6 bytes)");
}

TEST(JsonError, UseProblemsLoseNlohmannsTag) {
  try {
    (void)nlohmann::json(5).get<std::string>();
    FAIL();
  } catch (const nlohmann::json::exception& e) {
    EXPECT_EQ(json_use_problem(e), "unexpected JSON: type must be string, but is number");
  }
  try {
    (void)nlohmann::json::object().at("missing");
    FAIL();
  } catch (const nlohmann::json::exception& e) {
    EXPECT_EQ(json_use_problem(e), "unexpected JSON: key 'missing' not found");
  }
}

}  // namespace
}  // namespace ss
