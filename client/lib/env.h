// The robot side's one environment, as LevelDB's Env: how a file is replaced durably,
// appended to and synced, read, locked, and what time it is. Brain files, the session
// spool, the offline folders and the server's admin.token all go through it, so there is
// one durable write with one guarantee. Env::standard() is the machine's; the spool's
// power-loss test substitutes one that cuts the power between any two writes.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace flocke::client {

// A file only ever appended to (the spool's frames.log).
class AppendFile {
 public:
  virtual ~AppendFile() = default;
  // Appends all of `bytes`; on a failure the file is cut back to where it ended, so no torn
  // record is left behind, and Error(kIo) names the file.
  virtual void append(std::string_view bytes) = 0;
  // What was appended survives a power cut once this returns; Error(kIo) otherwise.
  virtual void sync() = 0;
};

// An exclusive lock on a file, held while this lives (released too if the process dies).
class FileLock {
 public:
  virtual ~FileLock() = default;
};

class Env {
 public:
  virtual ~Env() = default;
  static Env& standard();

  // Replaces `path` with `bytes` so that a crash or a power cut leaves the old file or the
  // new one, whole: a temporary file of its own in the same folder (two writers never share
  // one), fsync, rename over `path`, fsync of the folder. Error(kNotFound) when the folder
  // does not exist, Error(kIo) naming the file for any other failure.
  virtual void write_file_durably(const std::filesystem::path& path, std::string_view bytes,
                                  mode_t mode = 0644) = 0;
  // Replaces `path` without syncing: for a hint a power cut may lose or cut short.
  virtual void write_file_quickly(const std::filesystem::path& path, std::string_view bytes) = 0;
  // Error(kNotFound) naming the file when there is none, Error(kIo) when it cannot be read.
  virtual std::string read_file(const std::filesystem::path& path) = 0;
  virtual std::unique_ptr<AppendFile> open_append(const std::filesystem::path& path) = 0;
  // The lock on `path` (made if missing), or nullptr while someone else holds it.
  virtual std::unique_ptr<FileLock> try_lock(const std::filesystem::path& path) = 0;
  // fsync of a file written and closed elsewhere (a telemetry file); Error(kIo).
  virtual void sync_file(const std::filesystem::path& path) = 0;
  // Removes a folder and what is in it (a spool the server has whole); no error if absent.
  virtual void remove_all(const std::filesystem::path& path) = 0;
  virtual std::chrono::system_clock::time_point now() = 0;

  // Whether `name` is one of write_file_durably's temporary files, which a crash in the
  // middle of one leaves behind: readers of a folder skip them.
  static bool is_temporary_name(const std::string& name);
};

}  // namespace flocke::client
