#pragma once
// The autosave folder and crash recovery.
//
// Each running studio owns a session lock "session-<pid>.lock" (pid, process start time, boot id,
// host) and, once it has autosaved, "autosave-<pid>.ssproj". A clean exit removes both. On start,
// a session whose lock names a process that no longer runs (or a pid reused since: another start
// time or boot) has crashed; the newest project it left is moved to "recovered-<pid>.ssproj" of
// the new session and offered for restore. Renaming makes the hand-over safe against two studios
// starting at once, and keeping the recovered file apart from the new autosave means idle
// autosaves never overwrite it before the user has decided. Older crashed sessions stay in the
// folder and are offered on later starts. Sessions of other hosts (shared home) are left alone.
#include "core/scene/scene.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace ss {

class AutosaveStore {
 public:
  // `dir` is the autosave folder itself; it is created by begin_session().
  explicit AutosaveStore(std::filesystem::path dir = default_dir());
  // $STRAND_STUDIO_STATE_DIR/autosave when that variable is set, else
  // $XDG_STATE_HOME/strand-studio/autosave (absolute XDG_STATE_HOME only), else
  // ~/.local/state/strand-studio/autosave.
  static std::filesystem::path default_dir();

  const std::filesystem::path& dir() const { return dir_; }

  // Creates the folder, writes this process's lock and takes over the newest autosave a crashed
  // session left (see has_recoverable). Throws FileError when the folder or lock cannot be written.
  // Does nothing while a session is active.
  void begin_session();
  bool session_active() const { return active_; }

  // A previous session crashed and left an autosave, now at recoverable_path().
  bool has_recoverable() const { return recoverable_; }
  std::filesystem::path recoverable_path() const;
  // Modification time of the recoverable file (when the crashed session last autosaved).
  std::filesystem::file_time_type recoverable_time() const { return recoverable_time_; }

  // Atomically writes the scene and studio state as this session's autosave. Throws FileError
  // (also when begin_session() has not been called); the previous autosave is then kept.
  void save(const Scene& scene, const nlohmann::json& studio_state);
  // Path of this session's autosave (which may not exist yet).
  std::filesystem::path autosave_path() const;

  // Removes this session's autosave and the recovered file: after the user saved, or declined
  // the restore. has_recoverable() is false afterwards.
  void discard();
  // Clean exit: removes the autosave, the recovered file and the lock.
  void end_session();
  // Exit with unsaved work (the studio was told to stop by a signal): removes only the lock. The
  // autosave and any recovered file stay, and the next start offers the newest for restore (a
  // session without a lock is over).
  void end_session_keeping_work();

 private:
  std::filesystem::path lock_path() const;

  std::filesystem::path dir_;
  bool active_ = false;
  bool recoverable_ = false;
  std::filesystem::file_time_type recoverable_time_{};
};

}  // namespace ss
