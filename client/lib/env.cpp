// Env::standard(): POSIX files, flock and the system clock.
#include "client/lib/env.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "proto/error.h"

namespace flocke::client {
namespace {

constexpr std::string_view kTemporaryInfix = ".tmp.";

Error io_error(const std::string& what, const std::filesystem::path& path, int error) {
  return Error(ErrorKind::kIo,
               "cannot " + what + " " + path.string() + ": " + std::strerror(error));
}

void write_all(int fd, std::string_view bytes, const std::filesystem::path& path) {
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw io_error("write", path, n < 0 ? errno : ENOSPC);
    written += static_cast<std::size_t>(n);
  }
}

void sync_folder(const std::filesystem::path& folder) {
  const std::filesystem::path name = folder.empty() ? "." : folder;
  const int fd = ::open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw io_error("open the folder to sync it,", name, errno);
  const bool failed = ::fsync(fd) != 0;
  const int error = errno;
  ::close(fd);
  if (failed) throw io_error("sync the folder", name, error);
}

class PosixAppendFile final : public AppendFile {
 public:
  explicit PosixAppendFile(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) throw io_error("open", path, errno);
  }
  ~PosixAppendFile() override { ::close(fd_); }

  void append(std::string_view bytes) override {
    const off_t before = ::lseek(fd_, 0, SEEK_END);
    try {
      write_all(fd_, bytes, path_);
    } catch (const Error&) {
      if (before >= 0) (void)!::ftruncate(fd_, before);  // no torn record left
      throw;
    }
  }
  void sync() override {
    if (::fsync(fd_) != 0) throw io_error("sync", path_, errno);
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

class PosixFileLock final : public FileLock {
 public:
  explicit PosixFileLock(int fd) : fd_(fd) {}
  ~PosixFileLock() override { ::close(fd_); }  // and with it the lock

 private:
  int fd_;
};

class StandardEnv final : public Env {
 public:
  void write_file_durably(const std::filesystem::path& path, std::string_view bytes,
                          mode_t mode) override {
    std::string temporary = path.string() + std::string(kTemporaryInfix) + "XXXXXX";
    const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
    if (fd < 0) {
      const int error = errno;
      std::error_code ec;
      const auto folder =
          path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
      if (error == ENOENT && !std::filesystem::is_directory(folder, ec))
        throw Error(ErrorKind::kNotFound,
                    "cannot write " + path.string() + ": no folder " + folder.string());
      throw io_error("write", path, error);
    }
    try {
      if (::fchmod(fd, mode) != 0) throw io_error("set the mode of", temporary, errno);
      write_all(fd, bytes, temporary);
      if (::fsync(fd) != 0) throw io_error("sync", temporary, errno);  // bytes before the name
    } catch (...) {
      ::close(fd);
      ::unlink(temporary.c_str());
      throw;
    }
    ::close(fd);
    if (::rename(temporary.c_str(), path.c_str()) != 0) {
      const int error = errno;
      ::unlink(temporary.c_str());
      throw io_error("replace", path, error);
    }
    sync_folder(path.parent_path());
  }

  void write_file_quickly(const std::filesystem::path& path, std::string_view bytes) override {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw io_error("write", path, errno);
    try {
      write_all(fd, bytes, path);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
  }

  std::string read_file(const std::filesystem::path& path) override {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::error_code ec;
      if (!std::filesystem::exists(path, ec))
        throw Error(ErrorKind::kNotFound, "no " + path.string());
      throw io_error("read", path, errno);
    }
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
  }

  std::unique_ptr<AppendFile> open_append(const std::filesystem::path& path) override {
    return std::make_unique<PosixAppendFile>(path);
  }

  std::unique_ptr<FileLock> try_lock(const std::filesystem::path& path) override {
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw io_error("open the lock", path, errno);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd);
      return nullptr;
    }
    return std::make_unique<PosixFileLock>(fd);
  }

  void sync_file(const std::filesystem::path& path) override {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
      const int error = errno;
      if (fd >= 0) ::close(fd);
      throw io_error("sync", path, error);
    }
    ::close(fd);
  }

  void remove_all(const std::filesystem::path& path) override {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }

  std::chrono::system_clock::time_point now() override { return std::chrono::system_clock::now(); }
};

}  // namespace

Env& Env::standard() {
  static StandardEnv env;
  return env;
}

bool Env::is_temporary_name(const std::string& name) {
  return name.find(kTemporaryInfix) != std::string::npos;
}

}  // namespace flocke::client
