// Small durable files.
#include "client/lib/small_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "client/lib/brain_file.h"
#include "proto/error.h"

namespace flocke::client {

void write_small_file(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw Error(ErrorKind::kIo, "cannot write " + temp.string());
  }
  sync_file(temp);  // the bytes before the name: never an empty file after a power cut
  std::filesystem::rename(temp, path);
  sync_folder(path.parent_path());
}

std::string read_small_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorKind::kNotFound, "no " + path.string());
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void sync_file(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int error = errno;
    if (fd >= 0) ::close(fd);
    throw Error(ErrorKind::kIo, "cannot sync " + path.string() + ": " + std::strerror(error));
  }
  ::close(fd);
}

}  // namespace flocke::client
