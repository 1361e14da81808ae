// What a test reads of a running server from outside: a page of its HTTP port, one
// Prometheus metric of /metrics, and the process's resident memory from /proc (its peak
// over a stretch of time, sampled by a thread).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <string>
#include <thread>

namespace flocke::testing {

inline std::string http_get(unsigned port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return "";
  }
  // Connection: close, so the server ends the reply and the read does not wait out keep-alive.
  const std::string request =
      "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string reply;
  char buffer[65536];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;)
    reply.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  return reply;
}

// The value of an unlabelled metric on a /metrics page, or -1 when it is not there.
inline double metric(const std::string& page, const std::string& name) {
  const auto at = page.find("\n" + name + " ");
  return at == std::string::npos ? -1 : std::stod(page.substr(at + name.size() + 2));
}

// VmRSS of a process, bytes (0 once it is gone).
inline std::int64_t resident_bytes(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stoll(line.substr(6)) * 1024;
  }
  return 0;
}

// Samples a process's VmRSS every 5 ms from construction until peak() is read.
class PeakResidentBytes {
 public:
  explicit PeakResidentBytes(pid_t pid) : pid_(pid), thread_([this] {
    while (!done_) {
      peak_ = std::max(peak_.load(), resident_bytes(pid_));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }) {}
  ~PeakResidentBytes() { stop(); }
  std::int64_t peak() {
    stop();
    return peak_;
  }

 private:
  void stop() {
    done_ = true;
    if (thread_.joinable()) thread_.join();
  }
  pid_t pid_;
  std::atomic<bool> done_{false};
  std::atomic<std::int64_t> peak_{0};
  std::thread thread_;
};

}  // namespace flocke::testing
