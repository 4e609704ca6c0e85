#include "core/io/json_error.hpp"

#include <algorithm>

#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

namespace ss {

namespace {

constexpr int kNumberOverflow = 406;  // nlohmann's out_of_range id for a number beyond a double

}  // namespace

std::optional<std::size_t> json_parse_offset(const nlohmann::json::exception& e,
                                             std::size_t text_size) {
  const auto* parse = dynamic_cast<const nlohmann::json::parse_error*>(&e);
  if (!parse) return std::nullopt;
  // nlohmann counts the bytes read, so the offending byte is the one before.
  return std::min<std::size_t>(parse->byte > 0 ? parse->byte - 1 : 0, text_size);
}

std::string json_parse_problem(const nlohmann::json::exception& e, std::size_t text_size) {
  if (e.id == kNumberOverflow) {
    // The text is "... number overflow parsing '<token>'": quote the number ourselves.
    const std::string what = e.what();
    const auto first = what.find('\'');
    const auto last = what.rfind('\'');
    if (first != std::string::npos && last > first)
      return "a number is out of range (" +
             quote_token(std::string_view(what).substr(first + 1, last - first - 1)) + ")";
    return "a number is out of range";
  }
  const auto offset = json_parse_offset(e, text_size);
  if (!offset) return "not valid JSON";
  if (*offset >= text_size)
    return "not valid JSON: the text ends before the JSON does (" + std::to_string(text_size) +
           " bytes)";
  return "not valid JSON at byte " + std::to_string(*offset);
}

std::string json_use_problem(const nlohmann::json::exception& e) {
  std::string_view text = e.what();
  if (const auto tag = text.find("] "); text.rfind("[json.exception.", 0) == 0 && tag != text.npos)
    text.remove_prefix(tag + 2);
  return "unexpected JSON: " + one_line(text, 120);
}

void throw_json_file_error(const std::filesystem::path& path, std::string_view text,
                           const nlohmann::json::exception& e) {
  const std::string problem = json_parse_problem(e, text.size());
  const auto offset = json_parse_offset(e, text.size());
  if (!offset) throw FileError(path, problem);
  // Lines end at LF, CRLF or a lone CR, as in every text reader (text_line).
  std::size_t line = 1;
  for (std::size_t i = 0; i < *offset; ++i)
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 >= text.size() || text[i + 1] != '\n')))
      ++line;
  throw FileError::at_line(path, line, problem);
}

nlohmann::json parse_json_text(const std::filesystem::path& path, std::string_view text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw_json_file_error(path, text, e);
  }
}

}  // namespace ss
