// Brain file reading and atomic, durable writing.
#include "client/brain_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <string>
#include "core/brain_state.h"

namespace flocke {
namespace {

std::string system_error_text() { return std::strerror(errno); }

// Writes all of `bytes` to `fd`, or throws naming `path`.
void write_all(int fd, const std::string& bytes, const std::filesystem::path& path) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw BrainFileError(path.string() + ": cannot write brain file: " + system_error_text());
    written += static_cast<std::size_t>(n);
  }
}

// fsync of the folder makes the rename itself survive a power cut.
void sync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.empty() ? "." : directory.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // not fatal: the file itself is synced
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

proto::BrainState read_brain_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BrainFileError(path.string() + ": cannot open brain file");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  proto::BrainState state;
  if (!state.ParseFromString(bytes.str()) || state.format_version() == 0) {
    throw BrainFileError(path.string() + ": not a brain file (no valid BrainState)");
  }
  return state;
}

// Temporary file in the same folder (named by pid, so two writers do not share it),
// written and fsynced, then renamed over the target: a reader or a crash sees the old
// brain or the new one, never half of one.
void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state) {
  std::string bytes;
  if (!state.SerializeToString(&bytes))
    throw BrainFileError(path.string() + ": cannot serialise brain state");
  const std::filesystem::path temporary = path.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw BrainFileError(temporary.string() + ": cannot create brain file: " + system_error_text());
  try {
    write_all(fd, bytes, temporary);
    if (::fsync(fd) != 0)
      throw BrainFileError(temporary.string() + ": cannot sync brain file: " + system_error_text());
  } catch (...) {
    ::close(fd);
    ::unlink(temporary.c_str());
    throw;
  }
  ::close(fd);
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = system_error_text();
    ::unlink(temporary.c_str());
    throw BrainFileError(path.string() + ": cannot replace brain file: " + reason);
  }
  sync_directory(path.parent_path());
}

Brain load_brain_file(const std::filesystem::path& path, const BrainConfig& config) {
  const proto::BrainState state = read_brain_file(path);
  try {
    return restore_brain(state, config);
  } catch (const BrainStateError& e) {
    throw BrainFileError(path.string() + ": " + e.what());
  }
}

}  // namespace flocke
