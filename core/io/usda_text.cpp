#include "core/io/usda_text.hpp"

#include <charconv>
#include <cmath>

namespace ss::usda {

namespace {

template <class T>
void append_finite(std::string& out, T v) {
  char text[40];
  const auto result = std::to_chars(text, text + sizeof(text), v);
  out.append(text, result.ptr);
}

template <class T>
bool append_special(std::string& out, T v) {
  if (std::isnan(v)) {
    out += "nan";
    return true;
  }
  if (std::isinf(v)) {
    out += v < 0 ? "-inf" : "inf";
    return true;
  }
  return false;
}

bool identifier_start(unsigned char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
}

bool identifier_char(unsigned char c) {
  return identifier_start(c) || (c >= '0' && c <= '9');
}

// `name` with every run of bytes that may not appear in an identifier replaced by one '_'.
std::string sanitised(std::string_view name) {
  std::string out;
  bool in_run = false;
  for (char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (identifier_char(c)) {
      out += ch;
      in_run = false;
    } else if (!in_run) {
      out += '_';
      in_run = true;
    }
  }
  if (out.empty() || !identifier_start(static_cast<unsigned char>(out[0]))) out = "_" + out;
  return out;
}

}  // namespace

void append_number(std::string& out, float v) {
  if (!append_special(out, v)) append_finite(out, v);
}

void append_number(std::string& out, double v) {
  if (!append_special(out, v)) append_finite(out, v);
}

void append_number(std::string& out, std::int64_t v) {
  append_finite(out, v);
}

std::string quoted(std::string_view text) {
  static const char hex[] = "0123456789abcdef";
  std::string out = "\"";
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += "\\x";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

bool is_identifier(std::string_view name) {
  if (name.empty() || !identifier_start(static_cast<unsigned char>(name[0]))) return false;
  for (char c : name)
    if (!identifier_char(static_cast<unsigned char>(c))) return false;
  return true;
}

std::string PrimNames::unique(std::string_view name) {
  const std::string base = sanitised(name);
  std::string candidate = base;
  for (int n = 2; !taken_.insert(candidate).second; ++n) candidate = base + "_" + std::to_string(n);
  return candidate;
}

Writer::Writer(std::ostream& out) : out_(out) {
  buffer_.reserve(kFlushBytes + 4096);
}

Writer::~Writer() {
  flush();
}

void Writer::line(std::string_view text) {
  start();
  buffer_.append(text);
  end();
}

void Writer::open(std::string_view header) {
  line(header);
  line("{");
  ++depth_;
}

void Writer::close() {
  --depth_;
  line("}");
}

void Writer::start() {
  buffer_.append(static_cast<std::size_t>(4 * depth_), ' ');
}

void Writer::end() {
  buffer_ += '\n';
  maybe_flush();
}

void Writer::separator(std::size_t i, std::size_t per_line) {
  if (i == 0) return;
  if (i % per_line) {
    buffer_ += ", ";
    return;
  }
  buffer_ += ",\n";
  buffer_.append(static_cast<std::size_t>(4 * (depth_ + 1)), ' ');
  maybe_flush();
}

void Writer::tuple(const Eigen::Vector3f& v) {
  buffer_ += '(';
  append_number(buffer_, v.x());
  buffer_ += ", ";
  append_number(buffer_, v.y());
  buffer_ += ", ";
  append_number(buffer_, v.z());
  buffer_ += ')';
}

void Writer::matrix(const Eigen::Matrix4d& m) {
  buffer_ += "( ";
  for (int row = 0; row < 4; ++row) {
    buffer_ += row ? ", (" : "(";
    for (int col = 0; col < 4; ++col) {
      if (col) buffer_ += ", ";
      append_number(buffer_, m(col, row));
    }
    buffer_ += ')';
  }
  buffer_ += " )";
}

void Writer::flush() {
  if (buffer_.empty()) return;
  out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  buffer_.clear();
}

}  // namespace ss::usda
