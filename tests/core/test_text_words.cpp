#include "core/io/text_words.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ss {
namespace {

std::vector<std::string> words_of(std::string_view line) {
  std::vector<std::string> out;
  for (std::string_view w : split_words(line)) out.emplace_back(w);
  return out;
}

TEST(TextWords, SplitsOnSpacesTabsAndCarriageReturns) {
  using V = std::vector<std::string>;
  EXPECT_EQ(words_of("v 1.5  -2\t3"), (V{"v", "1.5", "-2", "3"}));
  EXPECT_EQ(words_of("  element vertex 8\r"), (V{"element", "vertex", "8"}));
  EXPECT_EQ(words_of("a\r\tb"), (V{"a", "b"}));
  EXPECT_TRUE(words_of("").empty());
  EXPECT_TRUE(words_of(" \t\r ").empty());
  // The views point into the line.
  const std::string line = "x yz";
  const auto w = split_words(line);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[1].data(), line.data() + 2);
}

TEST(TextWords, LinesEndAtLfCrlfOrLoneCr) {
  const std::string_view text = "a\nbb\r\nc\rd";
  std::vector<std::string> lines;
  for (std::size_t pos = 0; pos < text.size();) {
    const TextLine l = text_line(text, pos);
    lines.emplace_back(text.substr(pos, l.end - pos));
    pos = l.next;
  }
  EXPECT_EQ(lines, (std::vector<std::string>{"a", "bb", "c", "d"}));
  EXPECT_EQ(text_line("x\r", 0).next, 2u);
  EXPECT_EQ(text_line("x", 0).end, 1u);
  EXPECT_EQ(text_line("x", 0).next, 1u);
  EXPECT_EQ(text_line("\r\r\n", 0).next, 1u);  // a CR, then a CRLF: two empty lines
}

TEST(TextWords, QuotesTokensShortAndPrintable) {
  EXPECT_EQ(quote_token("1.5x"), "'1.5x'");
  EXPECT_EQ(quote_token(std::string("a\0b\x7f\xff", 5)), "'a\\x00b\\x7f\\xff'");
  EXPECT_EQ(quote_token(std::string(40, 'a')), "'" + std::string(40, 'a') + "'");
  EXPECT_EQ(quote_token(std::string(5000, 'a')), "'" + std::string(40, 'a') + "...' (5000 bytes)");
  EXPECT_EQ(quote_token("abcdef", 3), "'abc...' (6 bytes)");
  // Escapes count towards the limit: 100 binary bytes show as ten escapes.
  std::string escaped;
  for (int i = 0; i < 10; ++i) escaped += "\\xa1";
  EXPECT_EQ(quote_token(std::string(100, '\xa1')), "'" + escaped + "...' (100 bytes)");
  EXPECT_EQ(quote_token(""), "''");
}

TEST(TextWords, OneLineOfALibraryMessage) {
  EXPECT_EQ(one_line("JSON string too short.\n  at line 3\r\n"),
            "JSON string too short. at line 3");
  EXPECT_EQ(one_line("a\x01"
                     "b"),
            "a\\x01b");
  EXPECT_EQ(one_line(std::string(300, 'e')), std::string(100, 'e') + "...");
  EXPECT_EQ(one_line(""), "");
}

}  // namespace
}  // namespace ss
