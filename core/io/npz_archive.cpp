#include "core/io/npz_archive.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/text_words.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

namespace ss {

namespace fs = std::filesystem;

namespace {

static_assert(std::endian::native == std::endian::little);

// ---------------------------------------------------------------------------------------------
// .npy

// A problem inside one .npy byte stream, at an offset of that stream; the caller turns it into
// a FileError located in the file.
struct NpyProblem {
  std::size_t offset;
  std::string message;
};

enum class Dtype { F8, F4, I8, I4, U1 };

std::size_t item_size(Dtype d) {
  switch (d) {
    case Dtype::F8:
    case Dtype::I8:
      return 8;
    case Dtype::F4:
    case Dtype::I4:
      return 4;
    case Dtype::U1:
      return 1;
  }
  return 1;
}

// Parser of the header dictionary numpy writes with repr(), e.g.
// {'descr': '<f8', 'fortran_order': False, 'shape': (3, 4), }
class HeaderParser {
 public:
  HeaderParser(std::string_view text, std::size_t base) : s_(text), base_(base) {}

  void parse(Dtype& dtype, bool& fortran, std::vector<std::size_t>& shape) {
    bool have_descr = false, have_order = false, have_shape = false;
    skip_ws();
    expect('{');
    for (;;) {
      skip_ws();
      if (peek() == '}') break;
      const std::size_t key_at = i_;
      const std::string key = string_literal();
      skip_ws();
      expect(':');
      skip_ws();
      if (key == "descr") {
        if (have_descr) fail(key_at, "duplicate key 'descr'");
        have_descr = true;
        dtype = descr();
      } else if (key == "fortran_order") {
        if (have_order) fail(key_at, "duplicate key 'fortran_order'");
        have_order = true;
        fortran = boolean();
      } else if (key == "shape") {
        if (have_shape) fail(key_at, "duplicate key 'shape'");
        have_shape = true;
        shape = tuple();
      } else {
        fail(key_at, "unexpected key " + quote_token(key) + " in the .npy header");
      }
      skip_ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      if (peek() == '}') break;
      fail(i_, "expected ',' or '}' in the .npy header");
    }
    ++i_;
    skip_ws();
    if (i_ != s_.size()) fail(i_, "unexpected text after the .npy header dictionary");
    if (!have_descr || !have_order || !have_shape)
      fail(0, "the .npy header lacks 'descr', 'fortran_order' or 'shape'");
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& msg) const {
    throw NpyProblem{base_ + at, msg};
  }
  char peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void skip_ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r'))
      ++i_;
  }
  void expect(char c) {
    if (peek() != c) fail(i_, std::string("expected '") + c + "' in the .npy header");
    ++i_;
  }
  std::string string_literal() {
    const char q = peek();
    if (q != '\'' && q != '"') fail(i_, "expected a quoted string in the .npy header");
    const std::size_t start = ++i_;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\') fail(i_, "escape sequences are not supported in the .npy header");
      ++i_;
    }
    if (i_ >= s_.size()) fail(start, "unterminated string in the .npy header");
    return std::string(s_.substr(start, i_++ - start));
  }
  Dtype descr() {
    const std::size_t at = i_;
    if (peek() == '[') fail(at, "structured dtypes are not supported");
    const std::string d = string_literal();
    if (d == "<f8") return Dtype::F8;
    if (d == "<f4") return Dtype::F4;
    if (d == "<i8") return Dtype::I8;
    if (d == "<i4") return Dtype::I4;
    if (d == "|u1" || d == "<u1") return Dtype::U1;
    fail(at, "unsupported dtype " + quote_token(d) + " (supported: <f8, <f4, <i8, <i4, |u1)");
  }
  bool boolean() {
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    fail(i_, "fortran_order must be True or False");
  }
  std::vector<std::size_t> tuple() {
    std::vector<std::size_t> dims;
    expect('(');
    for (;;) {
      skip_ws();
      if (peek() == ')') break;
      const std::size_t at = i_;
      std::uint64_t v = 0;
      bool any = false;
      while (peek() >= '0' && peek() <= '9') {
        const auto digit = static_cast<std::uint64_t>(peek() - '0');
        if (v > (std::numeric_limits<std::uint64_t>::max() - digit) / 10)
          fail(at, "shape dimension is too large");
        v = v * 10 + digit;
        any = true;
        ++i_;
      }
      if (!any) fail(at, "expected a non-negative integer in the shape");
      if (peek() == 'L') ++i_;  // Python 2 long literals, as old numpy wrote them
      if (v > std::numeric_limits<std::size_t>::max()) fail(at, "shape dimension is too large");
      dims.push_back(static_cast<std::size_t>(v));
      skip_ws();
      if (peek() == ',') {
        ++i_;
        continue;
      }
      if (peek() != ')') fail(i_, "expected ',' or ')' in the shape");
    }
    ++i_;
    return dims;
  }

  std::string_view s_;
  std::size_t base_;
  std::size_t i_ = 0;
};

template <class T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

double element(Dtype d, const std::uint8_t* p) {
  switch (d) {
    case Dtype::F8:
      return load<double>(p);
    case Dtype::F4:
      return static_cast<double>(load<float>(p));
    case Dtype::I8:
      return static_cast<double>(load<std::int64_t>(p));
    case Dtype::I4:
      return static_cast<double>(load<std::int32_t>(p));
    case Dtype::U1:
      return static_cast<double>(*p);
  }
  return 0;
}

NpyArray parse_npy(std::span<const std::uint8_t> data) {
  static constexpr std::uint8_t kMagic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (data.size() < 10) throw NpyProblem{0, "truncated .npy header"};
  if (std::memcmp(data.data(), kMagic, 6) != 0) throw NpyProblem{0, "not a .npy array (bad magic)"};
  const unsigned major = data[6];
  std::size_t header_len = 0, header_at = 0;
  if (major == 1) {
    header_len = load<std::uint16_t>(data.data() + 8);
    header_at = 10;
  } else if (major == 2 || major == 3) {
    if (data.size() < 12) throw NpyProblem{0, "truncated .npy header"};
    header_len = load<std::uint32_t>(data.data() + 8);
    header_at = 12;
  } else {
    throw NpyProblem{6, "unsupported .npy format version " + std::to_string(major)};
  }
  if (header_len > data.size() - header_at)
    throw NpyProblem{8, "header length " + std::to_string(header_len) + " runs past the end (" +
                            std::to_string(data.size()) + " bytes)"};
  const std::string_view header(reinterpret_cast<const char*>(data.data() + header_at), header_len);
  Dtype dtype = Dtype::F8;
  bool fortran = false;
  NpyArray out;
  HeaderParser(header, header_at).parse(dtype, fortran, out.shape);

  const std::size_t body_at = header_at + header_len;
  const std::size_t body = data.size() - body_at;
  const std::size_t item = item_size(dtype);
  std::size_t count = 1;
  for (std::size_t d : out.shape) {
    if (d != 0 && count > std::numeric_limits<std::size_t>::max() / item / d)
      throw NpyProblem{header_at, "array shape is too large"};
    count *= d;
  }
  if (count > body / item)
    throw NpyProblem{body_at, "truncated array data: shape needs " + std::to_string(count * item) +
                                  " bytes, " + std::to_string(body) + " present"};
  if (count * item != body)
    throw NpyProblem{body_at + count * item,
                     std::to_string(body - count * item) + " unexpected bytes after the array"};

  out.values.resize(count);
  const std::uint8_t* src = data.data() + body_at;
  if (!fortran || out.shape.size() < 2) {
    for (std::size_t i = 0; i < count; ++i) out.values[i] = element(dtype, src + i * item);
    return out;
  }
  // Fortran order: walk the C-order destination with a multi-index and the matching
  // column-major source offset.
  const std::size_t rank = out.shape.size();
  std::vector<std::size_t> stride(rank), index(rank, 0);
  std::size_t s = 1;
  for (std::size_t k = 0; k < rank; ++k) {
    stride[k] = s;
    s *= out.shape[k];
  }
  std::size_t from = 0;
  for (std::size_t i = 0; i < count; ++i) {
    out.values[i] = element(dtype, src + from * item);
    for (std::size_t k = rank; k-- > 0;) {
      if (++index[k] < out.shape[k]) {
        from += stride[k];
        break;
      }
      from -= (out.shape[k] - 1) * stride[k];
      index[k] = 0;
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// ZIP

constexpr std::uint32_t kLocalSig = 0x04034b50, kCentralSig = 0x02014b50, kEndSig = 0x06054b50,
                        kZip64EndSig = 0x06064b50, kZip64LocatorSig = 0x07064b50;
constexpr std::uint64_t kLocalSize = 30, kCentralSize = 46, kEndSize = 22, kZip64EndSize = 56,
                        kZip64LocatorSize = 20;
// Deflate emits at most 258 bytes per two bits of input.
constexpr std::uint64_t kMaxDeflateRatio = 1032;

class Archive {
 public:
  explicit Archive(const fs::path& path) : path_(path), bytes_(read_file_bytes(path)) {}

  std::map<std::string, NpyArray> read() {
    locate_central_directory();
    std::vector<Entry> entries;
    entries.reserve(static_cast<std::size_t>(entries_));  // bounded by the directory size
    std::uint64_t pos = cd_offset_;
    for (std::uint64_t e = 0; e < entries_; ++e) entries.push_back(central_entry(pos));
    if (pos != cd_offset_ + cd_size_)
      fail_at(pos,
              "central directory size " + std::to_string(cd_size_) + " disagrees with its entries");
    check_disjoint(entries);

    std::map<std::string, NpyArray> out;
    for (const Entry& entry : entries) {
      if (entry.name.size() < 4 || entry.name.compare(entry.name.size() - 4, 4, ".npy") != 0)
        continue;
      const std::string key = entry.name.substr(0, entry.name.size() - 4);
      if (out.count(key)) fail(entry.central_at, entry, "duplicate entry name");
      const std::vector<std::uint8_t> data = extract(entry);
      try {
        out.emplace(key, parse_npy(data));
      } catch (const NpyProblem& p) {
        // Stored entries map one to one onto the file; deflated ones only to their header.
        const std::uint64_t where = entry.method == 0 ? entry.data_at + p.offset : entry.local_at;
        fail(where, entry, p.message + " (byte " + std::to_string(p.offset) + " of the entry)");
      }
    }
    return out;
  }

 private:
  struct Entry {
    std::string name;
    std::uint64_t central_at = 0, local_at = 0, data_at = 0;
    std::uint16_t flags = 0, method = 0;
    std::uint32_t crc = 0;
    std::uint64_t compressed = 0, uncompressed = 0;
  };

  [[noreturn]] void fail_at(std::uint64_t at, const std::string& msg) const {
    throw FileError::at_offset(path_, at, msg);
  }
  [[noreturn]] void fail(std::uint64_t at, const Entry& e, const std::string& msg) const {
    throw FileError::at_offset(path_, at, "entry " + quote_token(e.name) + ": " + msg);
  }

  std::uint64_t size() const { return bytes_.size(); }

  // Entries sharing their bytes would let a small file inflate to any size, once per entry.
  void check_disjoint(const std::vector<Entry>& entries) const {
    std::vector<const Entry*> by_offset;
    for (const Entry& e : entries) by_offset.push_back(&e);
    std::sort(by_offset.begin(), by_offset.end(),
              [](const Entry* a, const Entry* b) { return a->local_at < b->local_at; });
    for (std::size_t i = 1; i < by_offset.size(); ++i) {
      const Entry& prev = *by_offset[i - 1];
      const Entry& next = *by_offset[i];
      if (prev.data_at + prev.compressed > next.local_at)
        fail(next.central_at, next, "overlaps entry " + quote_token(prev.name));
    }
  }
  template <class T>
  T at(std::uint64_t offset) const {  // callers have bounded offset + sizeof(T) by size()
    return load<T>(bytes_.data() + offset);
  }

  void locate_central_directory() {
    if (size() < kEndSize) fail_at(0, "not a zip archive (too short for an end record)");
    // The end record is the last 22 bytes plus a comment of at most 65535 bytes; the first
    // candidate from the back whose comment length reaches exactly to the end is the one.
    std::optional<std::uint64_t> end;
    const std::uint64_t lowest = size() >= kEndSize + 0xFFFF ? size() - kEndSize - 0xFFFF : 0;
    for (std::uint64_t p = size() - kEndSize + 1; p-- > lowest;) {
      if (at<std::uint32_t>(p) == kEndSig && p + kEndSize + at<std::uint16_t>(p + 20) == size()) {
        end = p;
        break;
      }
    }
    if (!end) fail_at(size(), "not a zip archive (no end of central directory record)");
    const std::uint64_t e = *end;
    const std::uint16_t disk = at<std::uint16_t>(e + 4), cd_disk = at<std::uint16_t>(e + 6);
    std::uint64_t on_disk = at<std::uint16_t>(e + 8);
    entries_ = at<std::uint16_t>(e + 10);
    cd_size_ = at<std::uint32_t>(e + 12);
    cd_offset_ = at<std::uint32_t>(e + 16);
    std::uint64_t cd_limit = e;  // the central directory ends before the end records

    if (e >= kZip64LocatorSize && at<std::uint32_t>(e - kZip64LocatorSize) == kZip64LocatorSig) {
      const std::uint64_t loc = e - kZip64LocatorSize;
      const auto z = at<std::uint64_t>(loc + 8);
      if (at<std::uint32_t>(loc + 16) > 1)
        fail_at(loc, "multi-disk zip archives are not supported");
      if (z > loc || loc - z < kZip64EndSize || at<std::uint32_t>(z) != kZip64EndSig)
        fail_at(loc + 8, "zip64 end of central directory record missing or out of bounds");
      if (at<std::uint32_t>(z + 16) != 0 || at<std::uint32_t>(z + 20) != 0)
        fail_at(z + 16, "multi-disk zip archives are not supported");
      on_disk = at<std::uint64_t>(z + 24);
      entries_ = at<std::uint64_t>(z + 32);
      cd_size_ = at<std::uint64_t>(z + 40);
      cd_offset_ = at<std::uint64_t>(z + 48);
      cd_limit = z;
    } else if (disk != 0 || cd_disk != 0) {
      fail_at(e + 4, "multi-disk zip archives are not supported");
    }
    if (on_disk != entries_) fail_at(e + 8, "multi-disk zip archives are not supported");
    if (cd_offset_ > cd_limit || cd_size_ > cd_limit - cd_offset_)
      fail_at(e + 12, "central directory (offset " + std::to_string(cd_offset_) + ", size " +
                          std::to_string(cd_size_) + ") lies outside the file");
    if (entries_ > cd_size_ / kCentralSize)
      fail_at(e + 10, std::to_string(entries_) + " entries cannot fit a central directory of " +
                          std::to_string(cd_size_) + " bytes");
  }

  // Parses the central directory entry at `pos` and advances `pos` past it.
  Entry central_entry(std::uint64_t& pos) const {
    const std::uint64_t end = cd_offset_ + cd_size_;
    Entry e;
    e.central_at = pos;
    if (end - pos < kCentralSize || at<std::uint32_t>(pos) != kCentralSig)
      fail_at(pos, "bad central directory entry");
    e.flags = at<std::uint16_t>(pos + 8);
    e.method = at<std::uint16_t>(pos + 10);
    e.crc = at<std::uint32_t>(pos + 16);
    e.compressed = at<std::uint32_t>(pos + 20);
    e.uncompressed = at<std::uint32_t>(pos + 24);
    const std::uint64_t name_len = at<std::uint16_t>(pos + 28),
                        extra_len = at<std::uint16_t>(pos + 30),
                        comment_len = at<std::uint16_t>(pos + 32);
    const std::uint16_t disk = at<std::uint16_t>(pos + 34);
    e.local_at = at<std::uint32_t>(pos + 42);
    if (end - pos - kCentralSize < name_len + extra_len + comment_len)
      fail_at(pos, "central directory entry runs past the directory");
    const std::uint64_t name_at = pos + kCentralSize;
    e.name.assign(reinterpret_cast<const char*>(bytes_.data() + name_at), name_len);

    // Zip64 extended information: 64-bit values for exactly the fields saturated above.
    if (disk != 0) fail(pos, e, "multi-disk zip archives are not supported");
    const bool big_u = e.uncompressed == 0xFFFFFFFF, big_c = e.compressed == 0xFFFFFFFF,
               big_o = e.local_at == 0xFFFFFFFF;
    if (big_u || big_c || big_o) {
      bool found = false;
      std::uint64_t x = name_at + name_len;
      const std::uint64_t x_end = x + extra_len;
      while (x_end - x >= 4) {
        const std::uint16_t id = at<std::uint16_t>(x), len = at<std::uint16_t>(x + 2);
        if (x_end - x - 4 < len) fail(x, e, "extra field runs past its entry");
        if (id == 0x0001) {
          std::uint64_t f = x + 4;
          const std::uint64_t need = (std::uint64_t{big_u} + big_c + big_o) * 8u;
          if (len < need) fail(x, e, "zip64 extra field too short");
          if (big_u) e.uncompressed = at<std::uint64_t>(f), f += 8;
          if (big_c) e.compressed = at<std::uint64_t>(f), f += 8;
          if (big_o) e.local_at = at<std::uint64_t>(f), f += 8;
          found = true;
          break;
        }
        x += 4 + len;
      }
      if (!found) fail(pos, e, "saturated sizes without a zip64 extra field");
    }
    pos = name_at + name_len + extra_len + comment_len;

    if (e.flags & 0x0041) fail(e.central_at, e, "entry is encrypted");
    if (e.method != 0 && e.method != 8)
      fail(e.central_at, e,
           "unsupported compression method " + std::to_string(e.method) +
               " (supported: 0 stored, 8 deflate)");
    if (e.compressed > size())
      fail(e.central_at, e,
           "compressed size " + std::to_string(e.compressed) + " is larger than the file (" +
               std::to_string(size()) + " bytes)");
    if (e.method == 0 && e.compressed != e.uncompressed)
      fail(e.central_at, e, "stored entry with different compressed and uncompressed sizes");
    if (e.method == 8 && e.uncompressed / kMaxDeflateRatio > e.compressed + 1)
      fail(e.central_at, e,
           "uncompressed size " + std::to_string(e.uncompressed) + " is impossible for " +
               std::to_string(e.compressed) + " deflated bytes");

    // The local header repeats the name; its sizes may be zero or saturated (numpy always
    // writes zip64 local headers), so only its lengths are used.
    if (e.local_at > cd_offset_ || cd_offset_ - e.local_at < kLocalSize ||
        at<std::uint32_t>(e.local_at) != kLocalSig)
      fail(e.central_at + 42, e,
           "local header offset " + std::to_string(e.local_at) + " does not hold a local header");
    const std::uint64_t lname = at<std::uint16_t>(e.local_at + 26),
                        lextra = at<std::uint16_t>(e.local_at + 28);
    e.data_at = e.local_at + kLocalSize + lname + lextra;
    if (e.data_at > cd_offset_ || cd_offset_ - e.data_at < e.compressed)
      fail(e.local_at, e,
           "data (" + std::to_string(e.compressed) + " bytes at offset " +
               std::to_string(e.data_at) + ") runs past the end of the entry area");
    if (lname != name_len ||
        std::memcmp(bytes_.data() + e.local_at + kLocalSize, e.name.data(), name_len) != 0)
      fail(e.local_at, e, "local header names a different entry");
    return e;
  }

  std::vector<std::uint8_t> extract(const Entry& e) const {
    const std::uint8_t* src = bytes_.data() + e.data_at;
    std::vector<std::uint8_t> out =
        e.method == 0 ? std::vector<std::uint8_t>(src, src + e.compressed) : inflate_raw(e, src);
    // zlib takes at most UINT_MAX bytes per call.
    constexpr std::size_t kChunk = std::size_t{1} << 30;
    uLong crc = ::crc32(0L, Z_NULL, 0);
    for (std::size_t i = 0; i < out.size(); i += kChunk)
      crc = ::crc32(crc, out.data() + i, static_cast<uInt>(std::min(kChunk, out.size() - i)));
    if (static_cast<std::uint32_t>(crc) != e.crc)
      fail(e.data_at, e,
           "CRC-32 mismatch (stored " + hex(e.crc) + ", computed " +
               hex(static_cast<std::uint32_t>(crc)) + ")");
    return out;
  }

  std::vector<std::uint8_t> inflate_raw(const Entry& e, const std::uint8_t* src) const {
    // One byte more than declared, so a stream that inflates to more is caught.
    std::vector<std::uint8_t> out(static_cast<std::size_t>(e.uncompressed) + 1);
    z_stream z{};
    if (inflateInit2(&z, -MAX_WBITS) != Z_OK) fail(e.data_at, e, "cannot initialise zlib");
    constexpr std::uint64_t kChunk = std::uint64_t{1} << 30;
    std::uint64_t in_left = e.compressed, out_left = out.size();
    z.next_in = const_cast<Bytef*>(src);
    z.next_out = out.data();
    std::string problem;
    for (;;) {
      if (z.avail_in == 0 && in_left > 0) {
        z.avail_in = static_cast<uInt>(std::min(kChunk, in_left));
        in_left -= z.avail_in;
      }
      if (z.avail_out == 0 && out_left > 0) {
        z.avail_out = static_cast<uInt>(std::min(kChunk, out_left));
        out_left -= z.avail_out;
      }
      const int rc = inflate(&z, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) break;
      if (rc == Z_OK) continue;
      if (rc == Z_BUF_ERROR && z.avail_in == 0 && in_left == 0)
        problem = "deflate stream ends early (truncated entry)";
      else if (rc == Z_BUF_ERROR && z.avail_out == 0 && out_left == 0)
        problem = "inflates to more than the declared " + std::to_string(e.uncompressed) + " bytes";
      else
        problem = std::string("corrupt deflate data") + (z.msg ? std::string(": ") + z.msg : "");
      break;
    }
    const std::uint64_t produced = z.total_out;
    inflateEnd(&z);
    if (!problem.empty()) fail(e.data_at, e, problem);
    if (produced > e.uncompressed)
      fail(e.data_at, e,
           "inflates to more than the declared " + std::to_string(e.uncompressed) + " bytes");
    if (produced < e.uncompressed)
      fail(e.data_at, e,
           "inflates to " + std::to_string(produced) + " bytes, not the declared " +
               std::to_string(e.uncompressed));
    out.pop_back();
    return out;
  }

  static std::string hex(std::uint32_t v) {
    char buf[16];
    std::snprintf(buf, sizeof(buf), "%08x", v);
    return buf;
  }

  fs::path path_;
  std::vector<std::uint8_t> bytes_;
  std::uint64_t entries_ = 0, cd_size_ = 0, cd_offset_ = 0;
};

}  // namespace

std::map<std::string, NpyArray> read_npz(const fs::path& path) {
  return Archive(path).read();
}

NpyArray read_npy(const fs::path& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  try {
    return parse_npy(bytes);
  } catch (const NpyProblem& p) {
    throw FileError::at_offset(path, p.offset, p.message);
  }
}

}  // namespace ss
