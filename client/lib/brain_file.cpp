// Brain file reading and atomic, durable writing.
#include "client/lib/brain_file.h"

#include <fcntl.h>
#include <sys/stat.h>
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

}  // namespace

proto::BrainState read_brain_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const bool missing = !std::filesystem::exists(path);
    throw BrainFileError(
        path.string() + (missing ? ": no such brain file" : ": cannot open brain file"),
        missing ? ErrorKind::kNotFound : ErrorKind::kIo);
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  proto::BrainState state;
  if (!state.ParseFromString(bytes.str()) || state.format_version() == 0) {
    throw BrainFileError(path.string() + ": not a brain file (no valid BrainState)",
                         ErrorKind::kCorrupt);
  }
  return state;
}

void require_brain_file_folder(const std::filesystem::path& path) {
  const std::filesystem::path folder = path.parent_path().empty() ? "." : path.parent_path();
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw BrainFileError(
        path.string() + ": cannot save a brain there: no folder " + folder.string(),
        ErrorKind::kNotFound);
  }
}

void sync_folder(const std::filesystem::path& folder) {
  const std::filesystem::path name = folder.empty() ? "." : folder;
  const int fd = ::open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0)
    throw BrainFileError(name.string() +
                         ": cannot open the folder to sync it: " + system_error_text());
  const bool failed = ::fsync(fd) != 0;
  const std::string reason = failed ? system_error_text() : "";
  ::close(fd);
  if (failed) throw BrainFileError(name.string() + ": cannot sync the folder: " + reason);
}

// A temporary file of its own in the same folder (mkstemp: two writers, threads or
// processes, never share one), written and fsynced, then renamed over the target and the
// folder fsynced: a reader or a crash sees the old brain or the new one, never half.
void write_brain_file(const std::filesystem::path& path, const proto::BrainState& state) {
  try {
    check_brain_state(state);
  } catch (const BrainStateError& e) {
    throw BrainFileError(path.string() + ": not written: " + e.what(), ErrorKind::kInvalidArgument);
  }
  std::string bytes;
  if (!state.SerializeToString(&bytes))
    throw BrainFileError(path.string() + ": cannot serialise brain state");
  std::string temporary = path.string() + ".tmp.XXXXXX";
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0)
    throw BrainFileError(path.string() + ": cannot create brain file: " + system_error_text(),
                         errno == ENOENT ? ErrorKind::kNotFound : ErrorKind::kIo);
  try {
    if (::fchmod(fd, 0644) != 0)
      throw BrainFileError(temporary + ": cannot set permissions: " + system_error_text());
    write_all(fd, bytes, temporary);
    if (::fsync(fd) != 0)
      throw BrainFileError(temporary + ": cannot sync brain file: " + system_error_text());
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
  sync_folder(path.parent_path());
}

Brain load_brain_file(const std::filesystem::path& path, const BrainConfig& config) {
  const proto::BrainState state = read_brain_file(path);
  try {
    return restore_brain(state, config);
  } catch (const BrainStateError& e) {
    throw BrainFileError(path.string() + ": " + e.what(), e.kind());
  }
}

}  // namespace flocke
