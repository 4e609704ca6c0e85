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

}  // namespace
}  // namespace ss
