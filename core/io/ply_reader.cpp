#include "core/io/ply_reader.hpp"

#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <bit>
#include <charconv>
#include <cstring>
#include <utility>

namespace ss {

static_assert(std::endian::native == std::endian::little, "the PLY reader assumes little endian");

namespace {

bool parse_type(std::string_view s, PlyType* t) {
  static const std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::I8},    {"int8", PlyType::I8},     {"uchar", PlyType::U8},
      {"uint8", PlyType::U8},   {"short", PlyType::I16},   {"int16", PlyType::I16},
      {"ushort", PlyType::U16}, {"uint16", PlyType::U16},  {"int", PlyType::I32},
      {"int32", PlyType::I32},  {"uint", PlyType::U32},    {"uint32", PlyType::U32},
      {"float", PlyType::F32},  {"float32", PlyType::F32}, {"double", PlyType::F64},
      {"float64", PlyType::F64}};
  for (const auto& [n, v] : kNames)
    if (n == s) return *t = v, true;
  return false;
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

std::size_t ply_size_of(PlyType t) {
  switch (t) {
    case PlyType::I8:
    case PlyType::U8:
      return 1;
    case PlyType::I16:
    case PlyType::U16:
      return 2;
    case PlyType::I32:
    case PlyType::U32:
    case PlyType::F32:
      return 4;
    case PlyType::F64:
      return 8;
  }
  return 0;
}

bool ply_is_float(PlyType t) {
  return t == PlyType::F32 || t == PlyType::F64;
}

int PlyElement::find(std::string_view n) const {
  for (std::size_t i = 0; i < props.size(); ++i)
    if (props[i].name == n && !props[i].list) return static_cast<int>(i);
  return -1;
}

PlyHeader read_ply_header(std::span<const std::uint8_t> bytes, const std::filesystem::path& path) {
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  PlyHeader h;
  std::size_t at = 0, line = 0;
  bool have_format = false, ended = false, lone_cr = false;
  while (!ended) {
    const TextLine tl = text_line(text, at);
    if (tl.end == text.size())
      throw FileError::at_line(path, line + 1, "truncated header: no end_header line");
    const std::string_view l = text.substr(at, tl.end - at);
    // A header of lone-CR lines ends at the CR of end_header even if the binary data that
    // follows starts with an LF byte.
    if (line == 0) lone_cr = tl.next == tl.end + 1 && text[tl.end] == '\r';
    at = lone_cr ? tl.end + 1 : tl.next;
    ++line;
    const auto w = split_words(l);
    if (line == 1) {
      if (w.size() != 1 || w[0] != "ply") throw FileError::at_line(path, 1, "not a PLY file");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      if (w.size() != 3) throw FileError::at_line(path, line, "malformed format line");
      if (w[1] == "ascii") {
        h.ascii = true;
      } else if (w[1] == "binary_little_endian") {
        h.ascii = false;
      } else {
        throw FileError::at_line(path, line, "unsupported PLY format " + quote_token(w[1]));
      }
      have_format = true;
    } else if (w[0] == "element") {
      PlyElement e;
      std::uint64_t count = 0;
      if (w.size() != 3 || std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ptr !=
                               w[2].data() + w[2].size())
        throw FileError::at_line(path, line, "malformed element line");
      e.name = std::string(w[1]);
      e.count = count;
      e.line = line;
      h.elements.push_back(std::move(e));
    } else if (w[0] == "property") {
      if (h.elements.empty()) throw FileError::at_line(path, line, "property before any element");
      PlyProperty p;
      bool ok = false;
      if (w.size() == 3) {
        ok = parse_type(w[1], &p.type);
        p.name = std::string(w[2]);
      } else if (w.size() == 5 && w[1] == "list") {
        p.list = true;
        ok = parse_type(w[2], &p.count_type) && !ply_is_float(p.count_type) &&
             parse_type(w[3], &p.type);
        p.name = std::string(w[4]);
      }
      if (!ok) throw FileError::at_line(path, line, "malformed property line");
      h.elements.back().props.push_back(std::move(p));
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      throw FileError::at_line(path, line, "unknown header line " + quote_token(w[0]));
    }
  }
  if (!have_format) throw FileError::at_line(path, line, "header has no format line");
  h.body_offset = at;
  h.lines = line;

  const std::uint64_t body_size = bytes.size() - at;
  std::uint64_t minimum = 0;
  for (const PlyElement& e : h.elements) {
    std::uint64_t per = 0;
    for (const PlyProperty& p : e.props)
      per += h.ascii ? 1 : ply_size_of(p.list ? p.count_type : p.type);
    if (per == 0 && e.count > 0)
      throw FileError::at_line(path, e.line,
                               "element " + quote_token(e.name) + " has no properties");
    if (e.count > 0 && (e.count > body_size / per || minimum + e.count * per > body_size))
      throw FileError::at_line(path, e.line,
                               "element " + quote_token(e.name) + " count " +
                                   std::to_string(e.count) + " does not fit in the " +
                                   std::to_string(body_size) + " bytes after the header");
    minimum += e.count * per;
  }
  return h;
}

PlyBody::PlyBody(std::span<const std::uint8_t> bytes, const PlyHeader& header,
                 const std::filesystem::path& path)
    : b_(bytes),
      at_(header.body_offset),
      line_(header.lines + 1),
      ascii_(header.ascii),
      path_(path) {}

PlyBody::Mark PlyBody::mark() {
  if (ascii_) skip_space();
  return {at_, line_};
}

void PlyBody::fail(const Mark& m, const std::string& msg) const {
  if (ascii_) throw FileError::at_line(path_, m.line, msg);
  throw FileError::at_offset(path_, m.at, msg);
}

void PlyBody::fail(const std::string& msg) {
  const Mark m = mark();
  fail(m, msg);
}

bool PlyBody::at_end() {
  if (ascii_) skip_space();
  return at_ == b_.size();
}

const char* ply_type_name(PlyType t) {
  switch (t) {
    case PlyType::I8:
      return "char";
    case PlyType::U8:
      return "uchar";
    case PlyType::I16:
      return "short";
    case PlyType::U16:
      return "ushort";
    case PlyType::I32:
      return "int";
    case PlyType::U32:
      return "uint";
    case PlyType::F32:
      return "float";
    case PlyType::F64:
      return "double";
  }
  return "?";
}

double PlyBody::value(PlyType t) {
  if (ascii_) return ascii_value(t);
  const std::size_t n = ply_size_of(t);
  if (remaining() < n) fail("truncated: file ends inside a value");
  const std::uint8_t* p = b_.data() + at_;
  at_ += n;
  switch (t) {
    case PlyType::I8:
      return load<std::int8_t>(p);
    case PlyType::U8:
      return load<std::uint8_t>(p);
    case PlyType::I16:
      return load<std::int16_t>(p);
    case PlyType::U16:
      return load<std::uint16_t>(p);
    case PlyType::I32:
      return load<std::int32_t>(p);
    case PlyType::U32:
      return load<std::uint32_t>(p);
    case PlyType::F32:
      return load<float>(p);
    case PlyType::F64:
      return load<double>(p);
  }
  return 0;
}

double PlyBody::value(const PlyProperty& p) {
  property_ = &p.name;
  const double v = value(p.type);
  property_ = nullptr;
  return v;
}

std::size_t PlyBody::list_length(const PlyProperty& p) {
  property_ = &p.name;
  const double n = value(p.count_type);
  property_ = nullptr;  // an integer type: the header refuses float counts
  if (n < 0) fail("negative list length");
  if (n > static_cast<double>(remaining() / (ascii_ ? 1 : ply_size_of(p.type))))
    fail("truncated: list longer than the rest of the file (" +
         std::to_string(static_cast<std::uint64_t>(n)) + " values; the file ends first)");
  return static_cast<std::size_t>(n);
}

void PlyBody::skip(const PlyProperty& p) {
  const std::size_t n = p.list ? list_length(p) : 1;
  for (std::size_t k = 0; k < n; ++k) value(p);
}

void PlyBody::skip_space() {
  while (at_ < b_.size()) {
    const char c = static_cast<char>(b_[at_]);
    if (c == '\n' || (c == '\r' && (at_ + 1 == b_.size() || b_[at_ + 1] != '\n'))) {
      ++line_;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      break;
    }
    ++at_;
  }
}

double PlyBody::ascii_value(PlyType t) {
  skip_space();
  if (at_ == b_.size()) fail("truncated: file ends before the last value");
  const char* begin = reinterpret_cast<const char*>(b_.data()) + at_;
  const char* end = begin;
  const char* limit = reinterpret_cast<const char*>(b_.data()) + b_.size();
  while (end < limit && *end != ' ' && *end != '\t' && *end != '\r' && *end != '\n') ++end;
  const std::string_view token(begin, static_cast<std::size_t>(end - begin));
  const char* first = (begin < end && *begin == '+') ? begin + 1 : begin;
  double v = 0;
  if (ply_is_float(t)) {
    if (t == PlyType::F32) {
      float f = 0;
      const auto r = std::from_chars(first, end, f);
      if (r.ec != std::errc() || r.ptr != end)
        fail(number_problem(token, r.ptr == end ? r.ec : std::errc::invalid_argument));
      v = f;
    } else {
      const auto r = std::from_chars(first, end, v);
      if (r.ec != std::errc() || r.ptr != end)
        fail(number_problem(token, r.ptr == end ? r.ec : std::errc::invalid_argument));
    }
  } else {
    std::int64_t i = 0;
    const auto r = std::from_chars(first, end, i);
    if (r.ec != std::errc() || r.ptr != end) fail(quote_token(token) + " is not an integer");
    const bool is_signed = t == PlyType::I8 || t == PlyType::I16 || t == PlyType::I32;
    const int bits = static_cast<int>(8 * ply_size_of(t));
    const std::int64_t lo = is_signed ? -(std::int64_t{1} << (bits - 1)) : 0;
    const std::int64_t hi =
        is_signed ? (std::int64_t{1} << (bits - 1)) - 1 : (std::int64_t{1} << bits) - 1;
    if (i < lo || i > hi)
      fail((property_ ? "property " + quote_token(*property_) + ": " : std::string()) + "integer " +
           quote_token(token) + " is out of range of " + ply_type_name(t));
    v = static_cast<double>(i);
  }
  at_ = static_cast<std::size_t>(end - reinterpret_cast<const char*>(b_.data()));
  return v;
}

}  // namespace ss
