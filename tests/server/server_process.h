// A real flocke-server process for tests: a fresh data folder, a free 127.0.0.1 port (or
// the one it had, after a restart), its log captured; stopped with SIGTERM, or killed
// with SIGKILL to play a crash. Also runs the flocke CLI and captures what it prints.
#pragma once

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace flocke::testing {

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::filesystem::path fresh_folder(const std::string& what) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto dir = std::filesystem::temp_directory_path() /
             ("flocke-" + what + "-" + std::string(info->test_suite_name()) + "-" + info->name() +
              "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

class ServerProcess {
 public:
  // Starts flocke-server on a fresh data folder; extra flags are appended.
  explicit ServerProcess(std::filesystem::path data, std::vector<std::string> extra = {})
      : data_(std::move(data)), extra_(std::move(extra)) {
    start(0);
  }
  ~ServerProcess() {
    if (pid_ > 0) kill_now();
  }

  void start(unsigned port) {
    const auto ready = data_ / "ready";
    std::filesystem::remove(ready);
    std::vector<std::string> args = {FLOCKE_SERVER_BINARY,
                                     "--data",
                                     data_.string(),
                                     "--listen",
                                     "127.0.0.1:" + std::to_string(port),
                                     "--http",
                                     "127.0.0.1:0",
                                     "--ready-file",
                                     ready.string()};
    args.insert(args.end(), extra_.begin(), extra_.end());
    pid_ = ::fork();
    if (pid_ == 0) {
      std::FILE* log = std::fopen((data_ / "server.log").c_str(), "a");
      ::dup2(::fileno(log), 1);
      ::dup2(::fileno(log), 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (!std::filesystem::exists(ready)) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("flocke-server exited at start:\n" + log());
      }
      if (std::chrono::steady_clock::now() > deadline)
        throw std::runtime_error("flocke-server not ready in 20 s:\n" + log());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::istringstream(read_text(ready)) >> port_ >> http_port_;
  }

  // SIGTERM and wait: the graceful shutdown. Returns the exit status.
  int stop() {
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  // SIGKILL: a crash or a power cut of the process.
  void kill_now() {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  void restart() { start(port_); }

  unsigned port() const { return port_; }
  unsigned http_port() const { return http_port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  std::string admin_token() const {
    std::string token;
    std::istringstream(read_text(data_ / "admin.token")) >> token;
    return token;
  }
  std::string log() const { return read_text(data_ / "server.log"); }
  const std::filesystem::path& data() const { return data_; }
  pid_t pid() const { return pid_; }

 private:
  std::filesystem::path data_;
  std::vector<std::string> extra_;
  pid_t pid_ = -1;
  unsigned port_ = 0;
  unsigned http_port_ = 0;
};

struct CommandResult {
  int status = -1;
  std::string out;
  std::string err;
};

// Runs a program with arguments (no shell), capturing stdout and stderr.
inline CommandResult run_command(const std::vector<std::string>& args,
                                 const std::filesystem::path& scratch) {
  static int counter = 0;
  const auto out = scratch / ("out-" + std::to_string(++counter));
  const auto err = scratch / ("err-" + std::to_string(counter));
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* o = std::fopen(out.c_str(), "w");
    std::FILE* e = std::fopen(err.c_str(), "w");
    ::dup2(::fileno(o), 1);
    ::dup2(::fileno(e), 2);
    std::vector<char*> argv;
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return CommandResult{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status),
                       read_text(out), read_text(err)};
}

}  // namespace flocke::testing
