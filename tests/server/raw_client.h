// A client that writes exactly the bytes a test chooses (garbage, cut-off frames, lying
// lengths) and reads what the server answers, with a timeout: the hostile peer of the
// bad-input tests. Plain POSIX sockets, so nothing of ours sits in between.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fcntl.h>

#include <cerrno>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>

#include "proto/api.pb.h"
#include "proto/framing.h"

namespace flocke::testing {

class RawClient {
 public:
  // receive_buffer_bytes > 0 shrinks the socket's receive buffer (before connecting, so
  // the TCP window stays small): a peer that stops reading is then felt at once.
  // source_address (such as "127.0.0.2", any of 127/8 on Linux) plays another host.
  explicit RawClient(unsigned port, int receive_buffer_bytes = 0,
                     const char* source_address = nullptr) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer_bytes > 0)
      ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    if (source_address) {
      sockaddr_in source{};
      source.sin_family = AF_INET;
      ::inet_pton(AF_INET, source_address, &source.sin_addr);
      if (::bind(fd_, reinterpret_cast<sockaddr*>(&source), sizeof source) != 0)
        throw std::runtime_error(std::string("cannot bind to ") + source_address);
    }
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0)
      throw std::runtime_error("cannot connect to the test server");
  }
  ~RawClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  void write_bytes(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return;  // the server may already have closed: that is for read() to tell
      done += static_cast<std::size_t>(n);
    }
  }
  // Writes as much of `bytes` as the peer takes within `timeout` (it stops taking them when
  // it stops reading); returns how many bytes went.
  std::size_t write_for(const std::string& bytes, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::size_t done = 0;
    while (done < bytes.size()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) break;
      pollfd p{fd_, POLLOUT, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) break;
      const ssize_t n =
          ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL | MSG_DONTWAIT);
      if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) continue;
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    return done;
  }
  void send(const proto::Envelope& envelope) {
    std::string bytes;
    framing::append_record(envelope, bytes);
    write_bytes(bytes);
  }
  void send_request(std::uint64_t id, const proto::Request& request) {
    proto::Envelope e;
    e.set_request_id(id);
    *e.mutable_request() = request;
    send(e);
  }
  void hello(const std::string& token, std::uint32_t version = proto::PROTOCOL_VERSION) {
    proto::Request r;
    r.mutable_hello()->set_protocol_version(version);
    r.mutable_hello()->set_token(token);
    send_request(1, r);
  }

  // The next envelope, or nullopt if the server closed the connection or sent nothing
  // within the timeout.
  std::optional<proto::Envelope> read(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    proto::Envelope envelope;
    for (;;) {
      if (reader_.next(envelope)) return envelope;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return std::nullopt;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return std::nullopt;
      std::uint8_t buffer[65536];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) {
        closed_ = true;
        return std::nullopt;
      }
      reader_.feed({buffer, static_cast<std::size_t>(n)});
    }
  }
  // True once the server has closed its side (reads until then, within the timeout).
  bool closed_by_server(std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (!closed_ && std::chrono::steady_clock::now() < deadline) {
      if (!read(std::chrono::duration_cast<std::chrono::milliseconds>(
              deadline - std::chrono::steady_clock::now())))
        break;
    }
    return closed_;
  }

 private:
  int fd_ = -1;
  bool closed_ = false;
  framing::RecordReader reader_;
};

}  // namespace flocke::testing
