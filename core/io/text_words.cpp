#include "core/io/text_words.hpp"

#include <algorithm>

namespace ss {

std::vector<std::string_view> split_words(std::string_view line) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && space(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !space(line[j])) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

TextLine text_line(std::string_view text, std::size_t pos) {
  const std::size_t end = std::min(text.find_first_of("\r\n", pos), text.size());
  if (end == text.size()) return {end, end};
  const bool crlf = text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n';
  return {end, end + (crlf ? 2 : 1)};
}

std::string quote_token(std::string_view token, std::size_t max_chars) {
  static constexpr char kHex[] = "0123456789abcdef";
  // max_chars bounds what is shown, escapes included, so that binary bytes (four characters
  // each) cannot make the quote four times longer.
  std::string shown;
  std::size_t used = 0;
  for (; used < token.size(); ++used) {
    const auto u = static_cast<unsigned char>(token[used]);
    const bool plain = u >= 0x20 && u < 0x7f;
    if (shown.size() + (plain ? 1 : 4) > max_chars) break;
    if (plain) {
      shown += token[used];
    } else {
      shown += "\\x";
      shown += kHex[u >> 4];
      shown += kHex[u & 0xf];
    }
  }
  if (used < token.size()) return "'" + shown + "...' (" + std::to_string(token.size()) + " bytes)";
  return "'" + shown + "'";
}

std::string one_line(std::string_view text, std::size_t max_chars) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  bool space = false;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u == ' ' || u == '\t' || u == '\n' || u == '\r') {
      space = !out.empty();
      continue;
    }
    const std::size_t need = (space ? 1 : 0) + (u >= 0x20 && u < 0x7f ? 1 : 4);
    if (out.size() + need > max_chars) return out + "...";
    if (space) out += ' ';
    space = false;
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    }
  }
  return out;
}

std::string number_problem(std::string_view token, std::errc ec) {
  return quote_token(token) +
         (ec == std::errc::result_out_of_range ? " is out of range" : " is not a number");
}

}  // namespace ss
