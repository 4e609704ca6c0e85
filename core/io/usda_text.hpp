#pragma once
// The tokens of the USD text format (.usda) as the USD writer prints them: numbers in the
// shortest form that reads back to the same value, string literals, prim identifiers, and a
// buffered, indenting writer that streams large arrays to an std::ostream in pieces (a 100k x 100
// strand set is hundreds of megabytes of text; it never becomes one std::string).
#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <unordered_set>

namespace ss::usda {

// Appends the shortest decimal text that parses back to exactly `v` (std::to_chars, no locale);
// non-finite values as USD spells them: inf, -inf, nan.
void append_number(std::string& out, float v);
void append_number(std::string& out, double v);
void append_number(std::string& out, std::int64_t v);

// A USD string literal: in double quotes, with \" \\ \n \r \t escaped and every other control
// byte (below 0x20, and 0x7f) as \xHH; bytes from 0x80 up (UTF-8) are kept as they are.
std::string quoted(std::string_view text);

// True for a USD identifier: [A-Za-z_][A-Za-z0-9_]*.
bool is_identifier(std::string_view name);

// Prim names unique among the children of one prim.
class PrimNames {
 public:
  // `name` as an identifier: each run of other bytes (spaces, punctuation, a UTF-8 character)
  // becomes one '_', a leading digit gets a '_' in front, an empty name becomes "_". A result
  // already handed out gets "_2", "_3", ... appended.
  std::string unique(std::string_view name);

 private:
  std::unordered_set<std::string> taken_;
};

// Indented text onto a stream through a buffer flushed about every 256 KiB. Failures of the
// stream are left to its owner (AtomicFile reports them at commit).
class Writer {
 public:
  explicit Writer(std::ostream& out);
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Indentation, `text`, newline.
  void line(std::string_view text);
  // line(header), then "{" on its own line, and one more level of indentation.
  void open(std::string_view header);
  // One level less, then "}".
  void close();
  void indent() { ++depth_; }
  void outdent() { --depth_; }

  // Raw pieces of a line: start() writes the indentation, text() appends, end() the newline.
  void start();
  void text(std::string_view piece) { buffer_.append(piece); }
  void number(float v) { append_number(buffer_, v); }
  void number(double v) { append_number(buffer_, v); }
  void number(std::int64_t v) { append_number(buffer_, v); }
  void end();

  // Inside an array, before element `i`: ", " and, every `per_line` elements, a line break
  // with the indentation one deeper than the current line.
  void separator(std::size_t i, std::size_t per_line);
  // (x, y, z)
  void tuple(const Eigen::Vector3f& v);
  // A matrix4d value: four rows in USD's row-vector layout, i.e. the rows of m^T for a matrix
  // `m` that acts on column vectors (the translation goes in the last row).
  void matrix(const Eigen::Matrix4d& m);

  // Hands the buffer to the stream.
  void flush();

 private:
  void maybe_flush() {
    if (buffer_.size() >= kFlushBytes) flush();
  }
  static constexpr std::size_t kFlushBytes = 1 << 18;

  std::ostream& out_;
  std::string buffer_;
  int depth_ = 0;
};

}  // namespace ss::usda
