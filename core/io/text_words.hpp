#pragma once
// Splitting a line of a text format (OBJ, PLY headers, COLMAP text) into its words.
#include <string_view>
#include <vector>

namespace ss {

// The words of `line`: runs of characters other than space, tab and carriage return (so lines
// with Windows endings split the same). The views point into `line`.
std::vector<std::string_view> split_words(std::string_view line);

}  // namespace ss
