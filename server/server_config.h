// How flocke-server runs: its data folder, the addresses it listens on, TLS, threads,
// timeouts and limits. Read from a TOML file (--config), then overridden by flags;
// validate() says what is wrong in words a person can act on.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "proto/wire_defaults.h"

namespace flocke::server {

struct Endpoint {
  std::string host = "127.0.0.1";
  std::uint16_t port = 0;
  std::string text() const { return host + ":" + std::to_string(port); }
};
// "HOST:PORT" (port 0 = any free port); Error(kInvalidArgument) otherwise.
Endpoint parse_endpoint(std::string_view text);

inline constexpr std::uint16_t kDefaultHttpPort = 7434;

struct ServerConfig {
  std::filesystem::path data_dir = "flocke-data";
  Endpoint listen{wire::kDefaultHost, wire::kDefaultPort};
  std::optional<Endpoint> http = Endpoint{"127.0.0.1", kDefaultHttpPort};
  std::filesystem::path tls_cert;  // both set: the wire is TLS only
  std::filesystem::path tls_key;
  int workers = 1;                                    // training-job threads
  int io_threads = 2;                                 // network threads
  int storage_threads = 2;                            // threads that run requests against the store
  std::chrono::milliseconds idle_timeout{60'000};     // no message this long: closed
  std::chrono::milliseconds request_timeout{30'000};  // a frame begun must arrive within this
  std::chrono::milliseconds heartbeat{15'000};        // clients ping when idle this long
  std::uint32_t max_frame_bytes = wire::kDefaultMaxFrameBytes;
  int frame_window = 32;  // frame batches of one connection waiting to be stored
  std::size_t frame_window_bytes = 16u << 20;  // ... and their bytes: past either, reading waits
  std::size_t viewer_queue_bytes = 4u << 20;   // a slow viewer skips events beyond this
  std::size_t viewer_queue_bytes_per_address = 64u << 20;  // ... or its address's viewers
  // Hostile clients: what one may hold of the server before and after Hello.
  std::size_t max_connections = 10'000;
  std::size_t max_connections_per_address = 2'500;
  std::uint32_t max_hello_frame_bytes = 4096;       // the frames a client may send before Hello
  std::chrono::milliseconds hello_timeout{10'000};  // from connecting to a whole Hello frame
  std::size_t reply_queue_bytes = 1u << 20;         // unsent bytes past which requests wait unread
  std::size_t reply_queue_bytes_per_address = 4u << 20;   // ... of all of one address's
  std::chrono::milliseconds write_stall_timeout{60'000};  // over that, nothing sent: closed
  // The HTTP port (dashboard and /api/v1): bodies, the time a request may take to arrive
  // (and a kept-alive connection to idle), connections open at once.
  std::size_t http_max_body_bytes = 1u << 20;
  std::chrono::milliseconds http_request_timeout{10'000};
  std::size_t http_max_connections = 512;
  std::chrono::milliseconds job_lease{15'000};
  long job_frames_per_batch = 100;
  long max_job_steps = 10'000'000;

  bool tls() const { return !tls_cert.empty() || !tls_key.empty(); }
  // Error(kInvalidArgument) naming the setting.
  void validate() const;
};

// Settings from a TOML file (keys as the flags: data, listen, http, tls_cert, tls_key,
// workers, io_threads, storage_threads, idle_timeout_s, request_timeout_s, heartbeat_s,
// max_frame_bytes, frame_window, frame_window_bytes, job_lease_s, viewer_queue_bytes,
// viewer_queue_bytes_per_address,
// max_connections, max_connections_per_address, max_hello_frame_bytes, hello_timeout_s,
// reply_queue_bytes, reply_queue_bytes_per_address, write_stall_timeout_s,
// http_max_body_bytes, http_request_timeout_s, http_max_connections); unknown keys
// are an error.
void apply_config_file(const std::filesystem::path& path, ServerConfig& config);

}  // namespace flocke::server
