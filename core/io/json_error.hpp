#pragma once
// A JSON file that nlohmann::json cannot parse, reported in the studio's words: the file, the line
// and what is wrong ("a number is out of range (1e999)", "not valid JSON at column 7 (byte 31)"),
// never nlohmann's own text, which names neither the file nor its line.
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace ss {

// What is wrong, for an exception thrown by nlohmann::json::parse of a text of `text_size` bytes.
std::string json_parse_problem(const nlohmann::json::exception& e, std::size_t text_size);

// What is wrong, for an exception nlohmann::json threw while a parsed document was read (a
// value of the wrong type, a key or index that is missing): nlohmann's text without its
// "[json.exception...]" tag, made one short printable line.
std::string json_use_problem(const nlohmann::json::exception& e);

// The 0-based byte of the text where the parser stopped, when the exception says.
std::optional<std::size_t> json_parse_offset(const nlohmann::json::exception& e,
                                             std::size_t text_size);

// Rethrows an exception of nlohmann::json::parse(text), `text` read from `path`, as a FileError
// naming the file and, when known, the line.
[[noreturn]] void throw_json_file_error(const std::filesystem::path& path, std::string_view text,
                                        const nlohmann::json::exception& e);

// nlohmann::json::parse(text), failures thrown as FileError naming `path`.
nlohmann::json parse_json_text(const std::filesystem::path& path, std::string_view text);

}  // namespace ss
