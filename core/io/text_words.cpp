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

namespace {

// A byte as messages show it: printable ASCII as itself, anything else as \xNN.
bool is_plain(unsigned char u) {
  return u >= 0x20 && u < 0x7f;
}
std::size_t shown_size(unsigned char u) {
  return is_plain(u) ? 1 : 4;
}
void append_shown(std::string& out, unsigned char u) {
  static constexpr char kHex[] = "0123456789abcdef";
  if (is_plain(u)) {
    out += static_cast<char>(u);
    return;
  }
  out += "\\x";
  out += kHex[u >> 4];
  out += kHex[u & 0xf];
}

}  // namespace

std::string quote_token(std::string_view token, std::size_t max_chars) {
  // max_chars bounds what is shown, escapes included, so that binary bytes (four characters
  // each) cannot make the quote four times longer.
  std::string shown;
  std::size_t used = 0;
  for (; used < token.size(); ++used) {
    const auto u = static_cast<unsigned char>(token[used]);
    if (shown.size() + shown_size(u) > max_chars) break;
    append_shown(shown, u);
  }
  if (used < token.size()) return "'" + shown + "...' (" + std::to_string(token.size()) + " bytes)";
  return "'" + shown + "'";
}

std::string one_line(std::string_view text, std::size_t max_chars) {
  std::string out;
  bool space = false;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u == ' ' || u == '\t' || u == '\n' || u == '\r') {
      space = !out.empty();
      continue;
    }
    if (out.size() + (space ? 1 : 0) + shown_size(u) > max_chars) return out + "...";
    if (space) out += ' ';
    space = false;
    append_shown(out, u);
  }
  return out;
}

std::string number_problem(std::string_view token, std::errc ec) {
  return quote_token(token) +
         (ec == std::errc::result_out_of_range ? " is out of range" : " is not a number");
}

}  // namespace ss
