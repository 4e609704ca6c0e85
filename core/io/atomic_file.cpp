#include "core/io/atomic_file.hpp"

#include "core/io/file_error.hpp"

#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>
#include <streambuf>
#include <system_error>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ss {

namespace fs = std::filesystem;

namespace {

std::string errno_text(int error) {
  return std::generic_category().message(error);
}

// Writes all of `data`, retrying on EINTR and short writes. Returns 0 or the errno.
int write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
  return 0;
}

// An output stream buffer over a POSIX descriptor; large writes bypass the buffer. The first
// failing write(2) is remembered so the caller can report its errno.
class FdStreamBuf : public std::streambuf {
 public:
  explicit FdStreamBuf(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof(buffer_)); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!flush_buffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n <= 0) return 0;
    const auto room = static_cast<std::streamsize>(epptr() - pptr());
    if (n <= room) {
      std::memcpy(pptr(), s, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    if (!flush_buffer()) return 0;
    if (n < static_cast<std::streamsize>(sizeof(buffer_))) {
      std::memcpy(pptr(), s, static_cast<std::size_t>(n));
      pbump(static_cast<int>(n));
      return n;
    }
    if (const int e = write_all(fd_, s, static_cast<std::size_t>(n))) {
      error_ = e;
      return 0;
    }
    return n;
  }
  int sync() override { return flush_buffer() ? 0 : -1; }

 private:
  bool flush_buffer() {
    if (error_) return false;
    const auto n = static_cast<std::size_t>(pptr() - pbase());
    if (n > 0) {
      if (const int e = write_all(fd_, pbase(), n)) {
        error_ = e;
        return false;
      }
    }
    setp(buffer_, buffer_ + sizeof(buffer_));
    return true;
  }

  int fd_;
  int error_ = 0;
  char buffer_[1 << 16];
};

std::string temporary_prefix(const std::string& target_name) {
  return "." + target_name + ".tmp-";
}

std::string random_suffix() {
  static std::atomic<std::uint64_t> counter{0};
  static const std::uint64_t seed = [] {
    std::random_device device;
    return (static_cast<std::uint64_t>(device()) << 32) ^ device();
  }();
  std::uint64_t x = seed + 0x9e3779b97f4a7c15ull * ++counter;
  x ^= x >> 31;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 29;
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(x));
  return std::string(text, 8);
}

// Parses the writer's pid out of a temporary's name; 0 when the name is not one of ours.
pid_t temporary_owner(const std::string& name, const std::string& target_name) {
  if (name.size() < 2 || name[0] != '.') return 0;
  std::size_t at;
  if (!target_name.empty()) {
    const std::string prefix = temporary_prefix(target_name);
    if (name.compare(0, prefix.size(), prefix) != 0) return 0;
    at = prefix.size();
  } else {
    const std::size_t tmp = name.rfind(".tmp-");
    if (tmp == std::string::npos || tmp == 0) return 0;
    at = tmp + 5;
  }
  long long pid = 0;
  std::size_t i = at;
  for (; i < name.size() && name[i] >= '0' && name[i] <= '9' && i - at < 10; ++i)
    pid = pid * 10 + (name[i] - '0');
  if (i == at || i >= name.size() || name[i] != '-' || pid <= 0) return 0;
  const std::string rest = name.substr(i + 1);
  if (rest.size() != 8) return 0;
  for (char c : rest)
    if (!std::isxdigit(static_cast<unsigned char>(c))) return 0;
  return static_cast<pid_t>(pid);
}

bool process_alive(pid_t pid) {
  return ::kill(pid, 0) == 0 || errno == EPERM;
}

void fsync_directory(const fs::path& path, const fs::path& dir) {
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return;  // nothing more can be done once the rename happened
  const int rc = ::fsync(dfd);
  const int error = errno;
  ::close(dfd);
  // Some file systems cannot sync directories; the rename itself has succeeded.
  if (rc != 0 && error != EINVAL && error != ENOTSUP && error != EROFS)
    throw FileError(
        path, "saved, but syncing directory " + dir.string() + " failed: " + errno_text(error));
}

}  // namespace

bool is_atomic_temporary_name(const std::string& name) {
  return temporary_owner(name, {}) != 0;
}

std::size_t remove_stale_temporaries(const fs::path& dir, const std::string& target_name) {
  std::size_t removed = 0;
  std::error_code ec;
  fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec);
  if (ec) return 0;
  const pid_t self = ::getpid();
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    const pid_t owner = temporary_owner(name, target_name);
    if (owner == 0 || owner == self || process_alive(owner)) continue;
    std::error_code remove_ec;
    if (fs::remove(it->path(), remove_ec)) ++removed;
  }
  return removed;
}

struct AtomicFile::State {
  fs::path requested, path, dir, temp;
  int fd = -1;
  bool committed = false;
  std::unique_ptr<FdStreamBuf> buffer;
  std::unique_ptr<std::ostream> stream;

  // Closes and removes the temporary, then reports `message` for the requested path.
  [[noreturn]] void fail(const std::string& message) {
    discard();
    throw FileError(requested, message);
  }
  void discard() {
    if (fd >= 0) ::close(fd);
    fd = -1;
    if (!committed && !temp.empty()) ::unlink(temp.c_str());
  }
};

AtomicFile::AtomicFile(const fs::path& requested) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.requested = requested;
  s.path = requested;
  std::error_code ec;
  if (fs::is_symlink(s.path, ec)) {
    fs::path resolved = fs::canonical(s.path, ec);
    if (!ec) s.path = resolved;
  }
  if (s.path.filename().empty()) throw FileError(requested, "not a file path");
  s.dir = s.path.has_parent_path() ? s.path.parent_path() : fs::path(".");
  const std::string name = s.path.filename().string();

  remove_stale_temporaries(s.dir, name);

  const std::string prefix = temporary_prefix(name) + std::to_string(::getpid()) + "-";
  fs::path temp;
  for (int attempt = 0; attempt < 100 && s.fd < 0; ++attempt) {
    temp = s.dir / (prefix + random_suffix());
    s.fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (s.fd < 0 && errno != EEXIST)
      throw FileError(requested, "cannot create a temporary file in " + s.dir.string() + ": " +
                                     errno_text(errno));
  }
  if (s.fd < 0)
    throw FileError(requested, "cannot create a unique temporary file in " + s.dir.string());
  s.temp = temp;

  struct stat target_stat;
  if (::stat(s.path.c_str(), &target_stat) == 0 && S_ISREG(target_stat.st_mode))
    (void)::fchmod(s.fd, target_stat.st_mode & 07777);
  s.buffer = std::make_unique<FdStreamBuf>(s.fd);
  s.stream = std::make_unique<std::ostream>(s.buffer.get());
}

AtomicFile::~AtomicFile() {
  state_->discard();
}

std::ostream& AtomicFile::stream() {
  return *state_->stream;
}

void AtomicFile::write(const void* data, std::size_t bytes, const std::string& what) {
  State& s = *state_;
  s.stream->write(static_cast<const char*>(data), static_cast<std::streamsize>(bytes));
  if (!*s.stream) {
    const int error = s.buffer->error();
    s.fail("writing " + what + " failed" + (error ? ": " + errno_text(error) : std::string()));
  }
}

void AtomicFile::write_at(std::uint64_t offset, const void* data, std::size_t bytes,
                          const std::string& what) {
  State& s = *state_;
  s.stream->flush();  // what is buffered lands first; pwrite leaves the append position alone
  const char* p = static_cast<const char*>(data);
  for (std::size_t done = 0; done < bytes;) {
    const ssize_t n = ::pwrite(s.fd, p + done, bytes - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) s.fail("writing " + what + " failed: " + errno_text(n < 0 ? errno : ENOSPC));
    done += static_cast<std::size_t>(n);
  }
}

const fs::path& AtomicFile::path() const {
  return state_->requested;
}

void AtomicFile::commit() {
  State& s = *state_;
  if (s.committed || s.fd < 0) return;
  s.stream->flush();
  if (!*s.stream) {
    const int error = s.buffer->error();
    s.fail("writing " + s.temp.filename().string() + " failed" +
           (error ? ": " + errno_text(error) : std::string()));
  }
  if (::fsync(s.fd) != 0) s.fail("fsync failed: " + errno_text(errno));
  const int close_rc = ::close(s.fd);
  s.fd = -1;
  if (close_rc != 0) s.fail("close failed: " + errno_text(errno));
  if (::rename(s.temp.c_str(), s.path.c_str()) != 0) {
    const int error = errno;
    s.fail("cannot replace the file: " + errno_text(error));
  }
  s.committed = true;
  fsync_directory(s.requested, s.dir);
}

void write_file_atomic(const fs::path& requested, const std::function<void(std::ostream&)>& write) {
  AtomicFile file(requested);
  try {
    write(file.stream());
  } catch (const FileError&) {
    throw;  // the temporary goes with `file`
  } catch (const std::exception& e) {
    throw FileError(requested, e.what());
  }
  file.commit();
}

void write_file_atomic(const fs::path& path, std::span<const std::uint8_t> bytes) {
  write_file_atomic(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  });
}

void write_file_atomic(const fs::path& path, const std::string& text) {
  write_file_atomic(path, std::span<const std::uint8_t>(
                              reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

std::vector<std::uint8_t> read_file_bytes(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw FileError(path, "cannot open: " + errno_text(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st;
  if (::fstat(fd, &st) != 0) throw FileError(path, "cannot stat: " + errno_text(errno));
  if (!S_ISREG(st.st_mode)) throw FileError(path, "not a regular file");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(st.st_size));
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw FileError::at_offset(path, done, "read failed: " + errno_text(errno));
    }
    if (n == 0) throw FileError::at_offset(path, done, "file shrank while being read");
    done += static_cast<std::size_t>(n);
  }
  return bytes;
}

}  // namespace ss
