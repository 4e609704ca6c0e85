#include "core/io/autosave_store.hpp"

#include "core/io/atomic_file.hpp"
#include "core/io/file_error.hpp"
#include "core/io/project_file.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include <pwd.h>
#include <signal.h>
#include <unistd.h>

namespace ss {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const char* kLockPrefix = "session-";
const char* kLockSuffix = ".lock";
const char* kAutosavePrefix = "autosave-";
const char* kRecoveredPrefix = "recovered-";
const char* kProjectSuffix = ".ssproj";

std::string read_small_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::string text;
  char buffer[4096];
  while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > (1 << 16)) break;  // locks are tiny; anything larger is not one of ours
  }
  return text;
}

// Start time of a process in clock ticks since boot (field 22 of /proc/<pid>/stat), or "".
// Together with the pid it identifies a process across pid reuse.
std::string process_start_time(long long pid) {
  const std::string stat = read_small_file("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return "";
  std::istringstream fields(stat.substr(paren + 1));
  std::string field;
  // Fields after the command name start at field 3 (state); starttime is field 22.
  for (int i = 3; i <= 22; ++i)
    if (!(fields >> field)) return "";
  return field;
}

std::string boot_id() {
  std::string id = read_small_file("/proc/sys/kernel/random/boot_id");
  while (!id.empty() && (id.back() == '\n' || id.back() == ' ')) id.pop_back();
  return id;
}

std::string host_name() {
  char name[256] = {};
  if (::gethostname(name, sizeof(name) - 1) != 0) return "";
  return name;
}

// State letter of a process (field 3 of /proc/<pid>/stat), or '\0' when it cannot be read.
char process_state(long long pid) {
  const std::string stat = read_small_file("/proc/" + std::to_string(pid) + "/stat");
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos || paren + 2 >= stat.size()) return '\0';
  return stat[paren + 2];
}

// Whether the process runs. A zombie (state Z, or X while it is being reaped) has exited and only
// waits for its parent to collect its status: its session crashed like any other, so it counts as
// gone even though kill() still finds its pid.
bool process_exists(long long pid) {
  if (pid <= 0 || pid > std::numeric_limits<pid_t>::max()) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  const char state = process_state(pid);
  return state != 'Z' && state != 'X';
}

// Parses "<prefix><pid><suffix>"; returns the pid or 0.
long long parse_pid(const std::string& name, const std::string& prefix, const std::string& suffix) {
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return 0;
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.empty() || digits.size() > 10) return 0;
  long long pid = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return 0;
    pid = pid * 10 + (c - '0');
  }
  return pid;
}

struct SessionFiles {
  std::optional<fs::path> lock, autosave, recovered;
};

enum class Liveness { Alive, Dead, Foreign };

std::string json_string(const json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

Liveness judge(long long pid, const SessionFiles& files, long long self_pid,
               const std::string& self_start, const std::string& self_boot,
               const std::string& self_host) {
  if (!files.lock) return Liveness::Dead;  // a live session writes its lock before any autosave
  json lock;
  try {
    lock = json::parse(read_small_file(*files.lock));
  } catch (const json::exception&) {
    lock = json();
  }
  if (!lock.is_object()) return process_exists(pid) ? Liveness::Alive : Liveness::Dead;
  const std::string host = json_string(lock, "host");
  if (!host.empty() && !self_host.empty() && host != self_host) return Liveness::Foreign;
  const std::string boot = json_string(lock, "boot_id");
  if (!boot.empty() && !self_boot.empty() && boot != self_boot) return Liveness::Dead;
  const std::string start = json_string(lock, "start_time");
  if (pid == self_pid) return start == self_start ? Liveness::Alive : Liveness::Dead;
  if (!process_exists(pid)) return Liveness::Dead;
  const std::string current_start = process_start_time(pid);
  if (!start.empty() && !current_start.empty() && start != current_start) return Liveness::Dead;
  return Liveness::Alive;
}

fs::file_time_type mtime(const fs::path& p) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  return ec ? fs::file_time_type::min() : t;
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

}  // namespace

AutosaveStore::AutosaveStore(fs::path dir) : dir_(std::move(dir)) {}

fs::path AutosaveStore::default_dir() {
  if (const char* state = std::getenv("STRAND_STUDIO_STATE_DIR"); state && *state)
    return fs::path(state) / "autosave";
  if (const char* xdg = std::getenv("XDG_STATE_HOME"); xdg && *xdg && fs::path(xdg).is_absolute())
    return fs::path(xdg) / "strand-studio" / "autosave";
  fs::path home;
  if (const char* h = std::getenv("HOME"); h && *h) {
    home = h;
  } else if (const passwd* pw = ::getpwuid(::getuid()); pw && pw->pw_dir) {
    home = pw->pw_dir;
  } else {
    home = fs::temp_directory_path();
  }
  return home / ".local" / "state" / "strand-studio" / "autosave";
}

fs::path AutosaveStore::lock_path() const {
  return dir_ / (kLockPrefix + std::to_string(::getpid()) + kLockSuffix);
}

fs::path AutosaveStore::autosave_path() const {
  return dir_ / (kAutosavePrefix + std::to_string(::getpid()) + kProjectSuffix);
}

fs::path AutosaveStore::recoverable_path() const {
  if (!recoverable_) return {};
  return dir_ / (kRecoveredPrefix + std::to_string(::getpid()) + kProjectSuffix);
}

void AutosaveStore::begin_session() {
  if (active_) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw FileError(dir_, "cannot create the autosave folder: " + ec.message());
  remove_stale_temporaries(dir_);

  const long long self = ::getpid();
  const std::string self_start = process_start_time(self);
  const std::string self_boot = boot_id();
  const std::string self_host = host_name();

  // Group the folder's files by the session (pid) that wrote them, before our lock is written
  // (a stale lock of a previous boot may carry our pid).
  std::map<long long, SessionFiles> sessions;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (long long pid = parse_pid(name, kLockPrefix, kLockSuffix))
      sessions[pid].lock = it->path();
    else if (long long pid2 = parse_pid(name, kAutosavePrefix, kProjectSuffix))
      sessions[pid2].autosave = it->path();
    else if (long long pid3 = parse_pid(name, kRecoveredPrefix, kProjectSuffix))
      sessions[pid3].recovered = it->path();
  }
  std::vector<std::pair<long long, SessionFiles>> dead;
  for (const auto& [pid, files] : sessions)
    if (judge(pid, files, self, self_start, self_boot, self_host) == Liveness::Dead)
      dead.emplace_back(pid, files);

  const json lock = {{"pid", self},
                     {"start_time", self_start},
                     {"boot_id", self_boot},
                     {"host", self_host},
                     {"started_unix", std::chrono::duration_cast<std::chrono::seconds>(
                                          std::chrono::system_clock::now().time_since_epoch())
                                          .count()}};
  write_file_atomic(lock_path(), lock.dump(1));
  active_ = true;
  recoverable_ = false;

  // Per crashed session keep only its newest project; sessions with none just lose their lock.
  struct Candidate {
    long long pid;
    fs::path file;
    fs::file_time_type time;
    std::optional<fs::path> lock;
  };
  std::vector<Candidate> candidates;
  for (auto& [pid, files] : dead) {
    std::optional<fs::path> best;
    for (const auto& f : {files.autosave, files.recovered}) {
      if (!f) continue;
      if (!best || mtime(*f) > mtime(*best)) {
        if (best) remove_quietly(*best);
        best = f;
      } else {
        remove_quietly(*f);
      }
    }
    const std::optional<fs::path> dead_lock = pid == self ? std::nullopt : files.lock;
    if (best)
      candidates.push_back({pid, *best, mtime(*best), dead_lock});
    else if (dead_lock)
      remove_quietly(*dead_lock);
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.time > b.time; });
  const fs::path target = dir_ / (kRecoveredPrefix + std::to_string(self) + kProjectSuffix);
  for (const Candidate& c : candidates) {
    // rename() is the hand-over: of two studios starting at once only one gets the file.
    if (c.file != target && ::rename(c.file.c_str(), target.c_str()) != 0) continue;
    if (c.lock) remove_quietly(*c.lock);
    recoverable_ = true;
    recoverable_time_ = c.time;
    break;
  }
}

void AutosaveStore::save(const Scene& scene, const json& studio_state) {
  if (!active_) throw FileError(autosave_path(), "autosave session has not been started");
  save_project(scene, autosave_path(), studio_state);
}

void AutosaveStore::discard() {
  remove_quietly(autosave_path());
  remove_quietly(dir_ / (kRecoveredPrefix + std::to_string(::getpid()) + kProjectSuffix));
  recoverable_ = false;
}

void AutosaveStore::end_session() {
  discard();
  if (active_) remove_quietly(lock_path());
  active_ = false;
}

void AutosaveStore::end_session_keeping_work() {
  if (active_) remove_quietly(lock_path());
  active_ = false;
  recoverable_ = false;
}

}  // namespace ss
