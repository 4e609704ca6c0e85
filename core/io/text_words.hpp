#pragma once
// Splitting a line of a text format (OBJ, PLY headers, COLMAP text) into its words, and quoting
// a word of the file in an error message.
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace ss {

// The words of `line`: runs of characters other than space, tab and carriage return (so lines
// with Windows endings split the same). The views point into `line`.
std::vector<std::string_view> split_words(std::string_view line);

// The line of `text` that starts at `pos`: `end` is where its line break starts (text.size() for
// a last line without one) and `next` where the following line starts. A line ends at LF, CRLF
// or a lone CR, so files written on Unix, Windows and classic Mac OS read the same.
struct TextLine {
  std::size_t end;
  std::size_t next;
};
TextLine text_line(std::string_view text, std::size_t pos);

// `token` in single quotes for an error message: bytes other than printable ASCII written as
// \xNN, and a token whose quote would show more than `max_chars` characters (escapes included)
// cut with "..." and its length, so that a binary file or a huge line read as text still gives
// a short, one-line message: 'abc', 'a\x00b', 'aaaa...' (5000 bytes).
std::string quote_token(std::string_view token, std::size_t max_chars = 40);

// Another library's message (tinygltf, OpenCV) as one short printable line for a FileError:
// line breaks and runs of white space become one space, other bytes that are not printable ASCII
// \xNN, and a text longer than `max_chars` is cut with "...".
std::string one_line(std::string_view text, std::size_t max_chars = 100);

// What is wrong with `token` after std::from_chars failed on it with `ec`: "'x' is not a number",
// or "'1e-400' is out of range" for a number the type cannot hold.
std::string number_problem(std::string_view token, std::errc ec);

}  // namespace ss
