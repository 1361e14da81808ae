// An Env over the real one for the spool's power-loss test: it counts every write (a
// durable or quick file write, an append, a sync, a removal) and at the n-th the machine
// dies: that write is left half done (a durable write's temporary file, a prefix of the
// bytes) and the process exits at once, as a robot whose battery falls off. What each write
// achieved goes to a journal the test reads afterwards (the synced length of each appended
// file, which files were written quickly), and power_on() then makes the folder what the
// machine finds at the next boot: of an appended file's bytes after its last sync none,
// some, or some then zeros survive; a quickly written file survives whole, empty or cut
// short. A durable write is one step here, so it is whole or absent.
#pragma once

#include <fcntl.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "client/lib/env.h"
#include "proto/error.h"

namespace flocke::testing {

class PowerCutEnv final : public client::Env {
 public:
  // Dies at write number `cut_at` (from 1); `journal` is appended to as writes succeed.
  PowerCutEnv(std::uint64_t cut_at, std::filesystem::path journal)
      : cut_at_(cut_at), journal_(std::move(journal)) {}

  void note(const std::string& line) {
    const int fd = ::open(journal_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    const std::string text = line + "\n";
    (void)!::write(fd, text.data(), text.size());
    ::close(fd);
  }

  void write_file_durably(const std::filesystem::path& path, std::string_view bytes,
                          mode_t mode) override {
    if (step()) {
      std::ofstream(path.string() + ".tmp.cut") << bytes.substr(0, bytes.size() / 2);
      die();
    }
    real().write_file_durably(path, bytes, mode);
  }
  void write_file_quickly(const std::filesystem::path& path, std::string_view bytes) override {
    const bool dying = step();
    real().write_file_quickly(path, dying ? bytes.substr(0, bytes.size() / 2) : bytes);
    note("quick " + path.string());
    if (dying) die();
  }
  std::string read_file(const std::filesystem::path& path) override {
    return real().read_file(path);
  }
  std::unique_ptr<client::AppendFile> open_append(const std::filesystem::path& path) override {
    return std::make_unique<CountedAppend>(*this, path, real().open_append(path));
  }
  std::unique_ptr<client::FileLock> try_lock(const std::filesystem::path& path) override {
    return real().try_lock(path);
  }
  void sync_file(const std::filesystem::path& path) override {
    if (step()) die();
    real().sync_file(path);
  }
  void remove_all(const std::filesystem::path& path) override {
    if (step()) die();
    real().remove_all(path);
    note("removed " + path.string());
  }
  std::chrono::system_clock::time_point now() override { return real().now(); }

  // After the process that wrote died: the power loss, as the journal says, `seed` picking
  // each file's fate. Returns the synced length of each appended file.
  static std::map<std::string, std::uint64_t> power_on(const std::filesystem::path& journal,
                                                       std::uint64_t seed) {
    std::map<std::string, std::uint64_t> synced;
    std::set<std::string> quick;
    std::ifstream in(journal);
    for (std::string kind, path; in >> kind >> path;) {
      if (kind == "sync") in >> synced[path];
      if (kind == "quick") quick.insert(path);
      if (kind == "append") synced.try_emplace(path, 0);
    }
    std::mt19937_64 random(seed);
    for (const auto& [path, length] : synced) {
      std::error_code ec;
      const auto size = std::filesystem::file_size(path, ec);
      if (ec || size <= length) continue;
      const std::uint64_t kept = length + random() % (size - length + 1);
      switch (random() % 3) {
        case 0:
          std::filesystem::resize_file(path, length);
          break;                                                  // the rest never reached the disk
        case 1: std::filesystem::resize_file(path, kept); break;  // a part did
        default: {  // the length did, the data after `kept` did not: zeros
          std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
          f.seekp(static_cast<std::streamoff>(kept));
          f << std::string(size - kept, '\0');
        }
      }
    }
    for (const auto& path : quick) {
      std::error_code ec;
      const auto size = std::filesystem::file_size(path, ec);
      if (ec) continue;
      const auto fate = random() % 3;
      if (fate == 1) std::filesystem::resize_file(path, 0);
      if (fate == 2) std::filesystem::resize_file(path, size / 2);
    }
    return synced;
  }

 private:
  class CountedAppend final : public client::AppendFile {
   public:
    CountedAppend(PowerCutEnv& env, std::filesystem::path path,
                  std::unique_ptr<client::AppendFile> real)
        : env_(env), path_(std::move(path)), real_(std::move(real)) {
      env_.note("append " + path_.string());
    }
    void append(std::string_view bytes) override {
      const bool dying = env_.step();
      real_->append(dying ? bytes.substr(0, bytes.size() / 2) : bytes);
      size_ += dying ? bytes.size() / 2 : bytes.size();
      if (dying) env_.die();
    }
    void sync() override {
      if (env_.step()) env_.die();
      real_->sync();
      env_.note("sync " + path_.string() + " " + std::to_string(size_));
    }

   private:
    PowerCutEnv& env_;
    std::filesystem::path path_;
    std::unique_ptr<client::AppendFile> real_;
    std::uint64_t size_ = 0;  // a fresh log: the spool's frames.log is made by its session
  };

  static client::Env& real() { return client::Env::standard(); }
  bool step() {
    std::lock_guard lock(mutex_);
    return ++writes_ == cut_at_;
  }
  [[noreturn]] void die() {
    note("cut " + std::to_string(cut_at_));
    std::_Exit(0);
  }

  std::uint64_t cut_at_;
  std::filesystem::path journal_;
  std::mutex mutex_;
  std::uint64_t writes_ = 0;
};

}  // namespace flocke::testing
