// libflocke-client's link to flocke-server: connect (with retry and backoff), Hello with
// the token, then requests from any thread, each answered by its Response or rethrown as
// the server's flocke::Error. Events of a watch go to its handler; a stop request to the
// stop handler. One background thread runs the socket (plain TCP or TLS) and sends a
// Ping when the link is idle, so the server's idle timeout only closes dead links.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <string>

#include "proto/api.pb.h"
#include "proto/error.h"
#include "proto/wire_defaults.h"

namespace flocke::client {

struct ConnectOptions {
  std::string server = wire::kDefaultServer;  // HOST:PORT
  std::string token;
  std::string client_name = "libflocke-client";
  std::chrono::milliseconds connect_timeout{5000};
  std::chrono::milliseconds request_timeout{60'000};
  int attempts = 1;  // connection attempts before giving up; < 1 = until it succeeds
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{5000};
  bool tls = false;
  std::filesystem::path tls_ca;  // verify the server against these certificates ("" = system)
  bool tls_verify = true;
  std::uint32_t max_frame_bytes = wire::kDefaultMaxFrameBytes;
};

// Throws Error(kUnavailable) when the server cannot be reached in `attempts`, with the
// reason (refused, timed out, TLS failed), and the server's error for a refused Hello.
class ServerConnection {
 public:
  using EventHandler = std::function<void(const proto::Event&)>;

  static std::unique_ptr<ServerConnection> open(const ConnectOptions& options);
  ~ServerConnection();
  ServerConnection(const ServerConnection&) = delete;
  ServerConnection& operator=(const ServerConnection&) = delete;

  // Sends and waits for the answer; throws the server's error (its kind and message), or
  // Error(kUnavailable) when the link is lost or no answer comes within request_timeout.
  proto::Response call(const proto::Request& request);
  // Sends without waiting; the future holds the answer or the error.
  std::future<proto::Response> send(const proto::Request& request);
  // Sends a watch; `on_event` gets its events (on the connection's thread) until the
  // server ends the watch or the link closes; the future holds the first answer.
  std::future<proto::Response> send_watch(const proto::Request& request, EventHandler on_event);
  // Events for the sessions this connection runs arrive here (on the connection's thread):
  // stop requests, and how many watch (Event.watchers).
  void on_robot_event(EventHandler handler);

  const proto::HelloReply& hello() const { return hello_; }
  bool alive() const;
  void close();

  struct Link;  // the socket thread (internal; server_connection.cpp)

 private:
  explicit ServerConnection(std::shared_ptr<Link> link, proto::HelloReply hello);
  std::shared_ptr<Link> link_;
  proto::HelloReply hello_;
};

// The default server and token of the CLI: FLOCKE_SERVER and FLOCKE_TOKEN, else the
// local server (127.0.0.1:7433) and ./flocke-data/admin.token.
std::string default_server();
std::string default_token(const std::filesystem::path& data_dir = "flocke-data");
// The token in a file only its owner may read (mode 0600 or stricter, as a systemd unit's
// credentials); Error(kInvalidArgument) for a missing, empty or group/world-readable file.
std::string token_from_file(const std::filesystem::path& path);

}  // namespace flocke::client
