// flocke-server as an object: opens the store under the data folder (creating the first
// admin and its token file), listens on the wire (plain or TLS) and the HTTP port, runs
// the job workers, and shuts down gracefully: in-flight requests answered, frame
// batches stored, live sessions marked interrupted, running jobs back in the queue.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>

#include "server/server_config.h"

namespace flocke::server {

class Server {
 public:
  // Throws flocke::Error for a bad config, a store that does not open, or an address
  // that is taken; nothing is left half started.
  explicit Server(ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;  // the wire's bound port
  std::optional<std::uint16_t> http_port() const;
  std::filesystem::path admin_token_file() const;
  // Set when this start created the first admin (the token file is new).
  bool created_admin() const;

  // Serves until stop() (or SIGTERM/SIGINT when handle_signals), then shuts down.
  void run(bool handle_signals);
  // Thread-safe; returns at once, run() returns when the shutdown is done.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flocke::server
