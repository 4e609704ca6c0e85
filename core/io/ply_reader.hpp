#pragma once
// Reading PLY files (ASCII and binary little endian): the header, with every element's count
// checked against the bytes after it, and a reader of the body's values with error locations.
// Shared by the mesh and strand readers; errors are FileErrors naming the file and the line
// (header, ASCII body) or byte offset (binary body).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace ss {

enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

// The type's name as PLY headers spell it ("uchar", "float"...).
const char* ply_type_name(PlyType t);

// Bytes of one value of type t in a binary body.
std::size_t ply_size_of(PlyType t);
bool ply_is_float(PlyType t);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::F32;
  bool list = false;
  PlyType count_type = PlyType::U8;  // of a list's length
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
  std::size_t line = 0;  // header line declaring it

  // Index of the scalar (non-list) property called n, or -1.
  int find(std::string_view n) const;
};

struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;  // first byte after end_header
  std::size_t lines = 0;        // header lines, end_header included
};

// Parses the header of the PLY file held in `bytes` (called `path` in errors). Rejects formats
// other than ascii and binary_little_endian, and any element whose records could not fit in the
// bytes after the header (a binary record needs the sum of its fixed sizes, an ASCII record one
// character per property), so that no count is trusted before anything is allocated.
PlyHeader read_ply_header(std::span<const std::uint8_t> bytes, const std::filesystem::path& path);

// The values of a PLY body one at a time, in the header's format, knowing where it is: values
// are range-checked against their declared type (ASCII) and truncation is an error.
class PlyBody {
 public:
  PlyBody(std::span<const std::uint8_t> bytes, const PlyHeader& header,
          const std::filesystem::path& path);

  struct Mark {
    std::size_t at, line;
  };
  // Where the next value starts.
  Mark mark();
  [[noreturn]] void fail(const Mark& m, const std::string& msg) const;
  // Fails at the next value.
  [[noreturn]] void fail(const std::string& msg);
  std::size_t remaining() const { return b_.size() - at_; }
  // True when nothing but white space (ASCII) is left.
  bool at_end();
  double value(PlyType t);
  // A value of property p: as value(p.type), naming p when the value does not fit its type.
  double value(const PlyProperty& p);
  // Reads the length of list property p and checks that so many values can follow.
  std::size_t list_length(const PlyProperty& p);
  // Reads past one value of p, all of a list's values included.
  void skip(const PlyProperty& p);

 private:
  void skip_space();
  double ascii_value(PlyType t);

  std::span<const std::uint8_t> b_;
  std::size_t at_, line_;
  bool ascii_;
  std::filesystem::path path_;
  const std::string* property_ = nullptr;  // the property being read, for messages
};

}  // namespace ss
