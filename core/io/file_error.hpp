#pragma once
// The one exception type of core/io: every reader and writer reports a failure as a FileError
// naming the file and, when known, the byte offset or line where the problem was found.
// what() reads "<path>: <message>", "<path>@<offset>: <message>" or "<path>:<line>: <message>".
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace ss {

class FileError : public std::runtime_error {
 public:
  FileError(const std::filesystem::path& path, const std::string& msg)
      : std::runtime_error(path.string() + ": " + msg), path_(path), message_(msg) {}

  // An error located at a byte offset of the file (binary formats).
  static FileError at_offset(const std::filesystem::path& path, std::uint64_t offset,
                             const std::string& msg) {
    return FileError(path, msg, path.string() + "@" + std::to_string(offset) + ": " + msg, offset,
                     std::nullopt);
  }
  // An error located at a 1-based line of the file (text formats).
  static FileError at_line(const std::filesystem::path& path, std::size_t line,
                           const std::string& msg) {
    return FileError(path, msg, path.string() + ":" + std::to_string(line) + ": " + msg,
                     std::nullopt, line);
  }

  const std::filesystem::path& path() const { return path_; }
  // The message without the location prefix.
  const std::string& message() const { return message_; }
  const std::optional<std::uint64_t>& offset() const { return offset_; }
  const std::optional<std::size_t>& line() const { return line_; }

 private:
  FileError(const std::filesystem::path& path, const std::string& msg, const std::string& what,
            std::optional<std::uint64_t> offset, std::optional<std::size_t> line)
      : std::runtime_error(what), path_(path), message_(msg), offset_(offset), line_(line) {}

  std::filesystem::path path_;
  std::string message_;
  std::optional<std::uint64_t> offset_;
  std::optional<std::size_t> line_;
};

}  // namespace ss
