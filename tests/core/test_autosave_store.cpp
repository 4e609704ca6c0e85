#include "core/io/atomic_file.hpp"
#include "core/io/autosave_store.hpp"
#include "core/io/file_error.hpp"
#include "core/io/project_file.hpp"
#include "support/test_paths.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <optional>
#include <sstream>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using nlohmann::json;

namespace ss {
namespace {

Scene small_scene(const std::string& name) {
  Scene s;
  const NodeId group = s.add("Group", Payload());
  auto hair = std::make_shared<StrandSetData>(StrandSetData::uniform(3, 4));
  hair->positions.setRandom();
  s.add(name, std::shared_ptr<const StrandSetData>(hair), group);
  return s;
}

std::string name_of_last(const Scene& s) {
  return s.find(s.order().back())->name;
}

pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// A lock and autosave as a session of process `pid` would leave them.
void plant_session(const fs::path& dir, long long pid, const json& lock, const Scene* autosave) {
  write_file_atomic(dir / ("session-" + std::to_string(pid) + ".lock"), lock.dump());
  if (autosave)
    save_project(*autosave, dir / ("autosave-" + std::to_string(pid) + ".ssproj"),
                 json{{"origin", pid}});
}

class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value)
      ::setenv(name, value, 1);
    else
      ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace

TEST(AutosaveStore, DefaultDirectoryFollowsTheEnvironment) {
  {
    ScopedEnv state("STRAND_STUDIO_STATE_DIR", "/srv/state");
    EXPECT_EQ(AutosaveStore::default_dir(), fs::path("/srv/state/autosave"));
  }
  ScopedEnv state("STRAND_STUDIO_STATE_DIR", nullptr);
  {
    ScopedEnv xdg("XDG_STATE_HOME", "/home/u/.state");
    EXPECT_EQ(AutosaveStore::default_dir(), fs::path("/home/u/.state/strand-studio/autosave"));
  }
  ScopedEnv xdg("XDG_STATE_HOME", "relative/is/ignored");
  ScopedEnv home("HOME", "/home/someone");
  EXPECT_EQ(AutosaveStore::default_dir(),
            fs::path("/home/someone/.local/state/strand-studio/autosave"));
}

TEST(AutosaveStore, CleanSessionLeavesNothingBehind) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "clean") / "nested" / "autosave";
  AutosaveStore store(dir);
  EXPECT_THROW(store.save(small_scene("x"), {}), FileError);  // no session yet
  store.begin_session();
  EXPECT_FALSE(store.has_recoverable());
  EXPECT_TRUE(store.recoverable_path().empty());
  const fs::path lock = dir / ("session-" + std::to_string(::getpid()) + ".lock");
  ASSERT_TRUE(fs::exists(lock));
  const json lock_json = json::parse(std::ifstream(lock));
  EXPECT_EQ(lock_json["pid"], ::getpid());

  const Scene scene = small_scene("Autosaved hair");
  store.save(scene, json{{"workspace", "fit"}});
  ASSERT_TRUE(fs::exists(store.autosave_path()));
  Scene loaded;
  EXPECT_EQ(load_project(store.autosave_path(), loaded)["workspace"], "fit");
  EXPECT_EQ(name_of_last(loaded), "Autosaved hair");

  store.discard();
  EXPECT_FALSE(fs::exists(store.autosave_path()));
  store.save(scene, {});
  store.end_session();
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AutosaveStore, CrashedSessionIsOfferedForRestore) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "crash");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      AutosaveStore store(dir);
      store.begin_session();
      store.save(small_scene("Work before the crash"), json{{"workspace", "groom"}});
    } catch (...) {
      ::_exit(2);
    }
    ::raise(SIGKILL);  // no end_session: a crash
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));

  AutosaveStore store(dir);
  store.begin_session();
  ASSERT_TRUE(store.has_recoverable());
  const fs::path recovered = store.recoverable_path();
  ASSERT_TRUE(fs::exists(recovered));
  Scene restored;
  EXPECT_EQ(load_project(recovered, restored)["workspace"], "groom");
  EXPECT_EQ(name_of_last(restored), "Work before the crash");
  // The crashed session's files were handed over.
  EXPECT_FALSE(fs::exists(dir / ("session-" + std::to_string(child) + ".lock")));
  EXPECT_FALSE(fs::exists(dir / ("autosave-" + std::to_string(child) + ".ssproj")));

  // Autosaving the restored work does not overwrite the recovered file.
  store.save(small_scene("Edited after restore"), {});
  Scene again;
  load_project(recovered, again);
  EXPECT_EQ(name_of_last(again), "Work before the crash");

  store.discard();  // the user saved, or declined
  EXPECT_FALSE(store.has_recoverable());
  EXPECT_FALSE(fs::exists(recovered));
  store.end_session();
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AutosaveStore, LockOfADeadPidIsRecoverable) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "dead_pid");
  const pid_t dead = dead_pid();
  const Scene scene = small_scene("Left by a dead process");
  plant_session(dir, dead, json{{"pid", dead}}, &scene);
  AutosaveStore store(dir);
  store.begin_session();
  ASSERT_TRUE(store.has_recoverable());
  Scene restored;
  EXPECT_EQ(load_project(store.recoverable_path(), restored)["origin"], dead);
  EXPECT_EQ(name_of_last(restored), "Left by a dead process");
  store.end_session();
  EXPECT_TRUE(fs::is_empty(dir));
}

// Field `n` (1-based) of /proc/<pid>/stat, or "".
std::string stat_field(pid_t pid, int n) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  const std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t paren = stat.rfind(')');
  if (paren == std::string::npos) return "";
  std::istringstream fields(stat.substr(paren + 1));
  std::string field;
  for (int i = 3; i <= n; ++i)
    if (!(fields >> field)) return "";
  return field;
}

TEST(AutosaveStore, LockOfAZombieIsRecoverable) {
  // A process that exited but was not reaped by its parent is a zombie: kill(pid, 0) still finds
  // it, but its session is over.
  const fs::path dir = test::fresh_output_dir("autosave_store", "zombie");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) ::_exit(0);
  // Not waited for: poll until the kernel shows it as a zombie.
  for (int i = 0; i < 1000 && stat_field(child, 3) != "Z"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(stat_field(child, 3), "Z");
  ASSERT_EQ(::kill(child, 0), 0);
  const Scene scene = small_scene("Left by a zombie");
  // The lock's start time is the zombie's own, so only its state tells it is gone.
  plant_session(dir, child, json{{"pid", child}, {"start_time", stat_field(child, 22)}}, &scene);
  AutosaveStore store(dir);
  store.begin_session();
  EXPECT_TRUE(store.has_recoverable());
  store.end_session();
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AutosaveStore, LockOfALiveSessionIsNotRecoverable) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "live");
  // Our own live session, seen by a second store in the same process.
  AutosaveStore first(dir);
  first.begin_session();
  first.save(small_scene("Ours"), {});
  AutosaveStore second(dir);
  second.begin_session();
  EXPECT_FALSE(second.has_recoverable());
  EXPECT_TRUE(fs::exists(first.autosave_path()));
  first.end_session();

  // Another live process.
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[1]);
    char c;
    while (::read(pipe_fds[0], &c, 1) < 0) {
    }
    ::_exit(0);
  }
  ::close(pipe_fds[0]);
  const Scene scene = small_scene("Still running");
  plant_session(dir, child, json{{"pid", child}}, &scene);
  AutosaveStore third(dir);
  third.begin_session();
  EXPECT_FALSE(third.has_recoverable());
  EXPECT_TRUE(fs::exists(dir / ("autosave-" + std::to_string(child) + ".ssproj")));
  third.end_session();

  // Once it dies, its autosave becomes recoverable.
  ::close(pipe_fds[1]);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  AutosaveStore fourth(dir);
  fourth.begin_session();
  EXPECT_TRUE(fourth.has_recoverable());
  fourth.end_session();
}

TEST(AutosaveStore, ReusedPidOrRebootIsACrash) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "reused");
  const Scene scene = small_scene("From an earlier boot");
  // Our pid, but another start time: a previous process that happened to have our pid.
  plant_session(dir, ::getpid(), json{{"pid", ::getpid()}, {"start_time", "1"}}, &scene);
  AutosaveStore store(dir);
  store.begin_session();
  ASSERT_TRUE(store.has_recoverable());
  Scene restored;
  load_project(store.recoverable_path(), restored);
  EXPECT_EQ(name_of_last(restored), "From an earlier boot");
  store.end_session();

  // A live pid under another boot id.
  plant_session(dir, ::getppid(), json{{"pid", ::getppid()}, {"boot_id", "not-this-boot"}}, &scene);
  AutosaveStore after_reboot(dir);
  after_reboot.begin_session();
  EXPECT_TRUE(after_reboot.has_recoverable());
  after_reboot.end_session();
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AutosaveStore, OtherHostsAndEmptyLocks) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "hosts");
  const pid_t dead = dead_pid();
  const Scene scene = small_scene("Elsewhere");
  plant_session(dir, dead, json{{"pid", dead}, {"host", "some-other-machine-xyz"}}, &scene);
  const pid_t dead2 = dead_pid();
  plant_session(dir, dead2, json{{"pid", dead2}}, nullptr);  // crashed before autosaving
  AutosaveStore store(dir);
  store.begin_session();
  EXPECT_FALSE(store.has_recoverable());
  EXPECT_TRUE(fs::exists(dir / ("autosave-" + std::to_string(dead) + ".ssproj")));
  EXPECT_FALSE(fs::exists(dir / ("session-" + std::to_string(dead2) + ".lock")));
  store.end_session();
}

TEST(AutosaveStore, NewestCrashedSessionFirstOthersLater) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "several");
  const pid_t older = dead_pid(), newer = dead_pid();
  const Scene a = small_scene("Older crash"), b = small_scene("Newer crash");
  plant_session(dir, older, json{{"pid", older}}, &a);
  plant_session(dir, newer, json{{"pid", newer}}, &b);
  const auto now = fs::file_time_type::clock::now();
  fs::last_write_time(dir / ("autosave-" + std::to_string(older) + ".ssproj"),
                      now - std::chrono::hours(2));
  fs::last_write_time(dir / ("autosave-" + std::to_string(newer) + ".ssproj"),
                      now - std::chrono::hours(1));

  AutosaveStore first(dir);
  first.begin_session();
  ASSERT_TRUE(first.has_recoverable());
  Scene s;
  load_project(first.recoverable_path(), s);
  EXPECT_EQ(name_of_last(s), "Newer crash");
  first.end_session();

  AutosaveStore second(dir);
  second.begin_session();
  ASSERT_TRUE(second.has_recoverable());
  load_project(second.recoverable_path(), s);
  EXPECT_EQ(name_of_last(s), "Older crash");
  second.end_session();
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AutosaveStore, UnusableFolderThrows) {
  const fs::path dir = test::fresh_output_dir("autosave_store", "unusable");
  std::ofstream(dir / "file") << "x";
  AutosaveStore store(dir / "file" / "autosave");
  EXPECT_THROW(store.begin_session(), FileError);
  EXPECT_FALSE(store.session_active());
}

// A session ended by a signal with unsaved work drops its lock but keeps the autosave, which
// the next session takes over and offers.
TEST(AutosaveStore, SessionEndedKeepingWorkIsOfferedNextTime) {
  const auto dir = test::output_dir("autosave_keep_work") / "autosave";
  std::filesystem::remove_all(dir);
  Scene scene;
  scene.add("Kept", std::make_shared<StrandSetData>(StrandSetData::uniform(2, 3)));
  {
    AutosaveStore store(dir);
    store.begin_session();
    store.save(scene, nlohmann::json::object());
    store.end_session_keeping_work();
    EXPECT_FALSE(store.session_active());
    EXPECT_TRUE(std::filesystem::exists(store.autosave_path()));
  }
  AutosaveStore next(dir);
  next.begin_session();
  ASSERT_TRUE(next.has_recoverable());
  Scene recovered;
  load_project(next.recoverable_path(), recovered);
  EXPECT_EQ(recovered.first_of_kind(NodeKind::StrandSet)->name, "Kept");
  next.end_session();
}

}  // namespace ss
