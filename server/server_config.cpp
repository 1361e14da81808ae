// ServerConfig from TOML and its checks.
#include "server/server_config.h"

#include <toml++/toml.h>
#include <algorithm>
#include <charconv>

#include "proto/error.h"

namespace flocke::server {
namespace {

Error invalid(const std::string& message) { return Error(ErrorKind::kInvalidArgument, message); }

}  // namespace

Endpoint parse_endpoint(std::string_view text) {
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    throw invalid("'" + std::string(text) + "' is not HOST:PORT (such as " + wire::kDefaultServer +
                  ")");
  }
  unsigned port = 0;
  const std::string_view digits = text.substr(colon + 1);
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), port);
  if (ec != std::errc() || end != digits.data() + digits.size() || port > 65535) {
    throw invalid("'" + std::string(digits) + "' in '" + std::string(text) +
                  "' is not a port (0-65535)");
  }
  return Endpoint{std::string(text.substr(0, colon)), static_cast<std::uint16_t>(port)};
}

void ServerConfig::validate() const {
  if (data_dir.empty()) throw invalid("--data must name a folder");
  if (tls_cert.empty() != tls_key.empty()) throw invalid("TLS needs both --tls-cert and --tls-key");
  if (workers < 0 || workers > 64) throw invalid("--workers must be 0-64");
  if (io_threads < 1 || io_threads > 64) throw invalid("io_threads must be 1-64");
  if (storage_threads < 1 || storage_threads > 64) throw invalid("storage_threads must be 1-64");
  if (idle_timeout.count() <= 0 || request_timeout.count() <= 0 || heartbeat.count() <= 0)
    throw invalid("timeouts must be positive");
  if (heartbeat >= idle_timeout)
    throw invalid("the heartbeat must be shorter than the idle timeout");
  if (max_frame_bytes < 1024 || max_frame_bytes > (1u << 30))
    throw invalid("max_frame_bytes must be 1024 to 1 GiB");
  if (frame_window < 1 || frame_window > 4096) throw invalid("frame_window must be 1-4096");
  if (frame_window_bytes < (64u << 10)) throw invalid("frame_window_bytes must be at least 65536");
  if (max_connections < 1 || max_connections > 1'000'000)
    throw invalid("max_connections must be 1 to 1,000,000");
  if (max_connections_per_address < 1 || max_connections_per_address > max_connections)
    throw invalid("max_connections_per_address must be 1 to max_connections");
  if (max_hello_frame_bytes < 256 || max_hello_frame_bytes > max_frame_bytes)
    throw invalid("max_hello_frame_bytes must be 256 to max_frame_bytes");
  if (hello_timeout.count() <= 0 || write_stall_timeout.count() <= 0)
    throw invalid("timeouts must be positive");
  if (reply_queue_bytes < 4096) throw invalid("reply_queue_bytes must be at least 4096");
  if (reply_queue_bytes_per_address < reply_queue_bytes)
    throw invalid("reply_queue_bytes_per_address must be at least reply_queue_bytes");
  if (viewer_queue_bytes_per_address < viewer_queue_bytes)
    throw invalid("viewer_queue_bytes_per_address must be at least viewer_queue_bytes");
  if (http_max_body_bytes < 1024 || http_max_body_bytes > (1u << 30))
    throw invalid("http_max_body_bytes must be 1024 to 1 GiB");
  if (http_request_timeout.count() <= 0) throw invalid("timeouts must be positive");
  if (http_max_connections < 1 || http_max_connections > 100'000)
    throw invalid("http_max_connections must be 1 to 100,000");
  if (job_lease.count() < 1000) throw invalid("job_lease_s must be at least 1");
}

void apply_config_file(const std::filesystem::path& path, ServerConfig& config) {
  toml::table table;
  try {
    table = toml::parse_file(path.string());
  } catch (const toml::parse_error& e) {
    throw Error(
        e.source().begin.line == 0 ? ErrorKind::kNotFound : ErrorKind::kInvalidArgument,
        path.string() + ": " + std::string(e.description()) +
            (e.source().begin.line ? " (line " + std::to_string(e.source().begin.line) + ")" : ""));
  }
  const auto text = [&](std::string_view key) -> std::string {
    const auto v = table[key].value<std::string>();
    if (!v) throw invalid(path.string() + ": " + std::string(key) + " must be a string");
    return *v;
  };
  const auto number = [&](std::string_view key) -> std::int64_t {
    const auto v = table[key].value<std::int64_t>();
    if (!v) throw invalid(path.string() + ": " + std::string(key) + " must be an integer");
    return *v;
  };
  const auto ms = [&](std::string_view key) {
    return std::chrono::milliseconds(1000 * std::clamp<std::int64_t>(number(key), -1, 1ll << 31));
  };
  // A count or a size: negative is 0, which validate() refuses by name.
  const auto bytes = [&](std::string_view key) {
    return static_cast<std::size_t>(std::max<std::int64_t>(0, number(key)));
  };
  for (const auto& [key_node, value] : table) {
    const std::string key(key_node.str());
    if (key == "data")
      config.data_dir = text(key);
    else if (key == "listen")
      config.listen = parse_endpoint(text(key));
    else if (key == "http") {
      const std::string h = text(key);
      if (h == "off")
        config.http.reset();
      else
        config.http = parse_endpoint(h);
    } else if (key == "tls_cert")
      config.tls_cert = text(key);
    else if (key == "tls_key")
      config.tls_key = text(key);
    else if (key == "workers")
      config.workers = static_cast<int>(number(key));
    else if (key == "io_threads")
      config.io_threads = static_cast<int>(number(key));
    else if (key == "storage_threads")
      config.storage_threads = static_cast<int>(number(key));
    else if (key == "idle_timeout_s")
      config.idle_timeout = ms(key);
    else if (key == "request_timeout_s")
      config.request_timeout = ms(key);
    else if (key == "heartbeat_s")
      config.heartbeat = ms(key);
    else if (key == "max_frame_bytes")
      config.max_frame_bytes =
          static_cast<std::uint32_t>(std::clamp<std::int64_t>(number(key), 0, 1ll << 31));
    else if (key == "frame_window")
      config.frame_window = static_cast<int>(number(key));
    else if (key == "job_lease_s")
      config.job_lease = ms(key);
    else if (key == "viewer_queue_bytes")
      config.viewer_queue_bytes = bytes(key);
    else if (key == "viewer_queue_bytes_per_address")
      config.viewer_queue_bytes_per_address = bytes(key);
    else if (key == "frame_window_bytes")
      config.frame_window_bytes = bytes(key);
    else if (key == "max_connections")
      config.max_connections = bytes(key);
    else if (key == "max_connections_per_address")
      config.max_connections_per_address = bytes(key);
    else if (key == "max_hello_frame_bytes")
      config.max_hello_frame_bytes =
          static_cast<std::uint32_t>(std::clamp<std::int64_t>(number(key), 0, 1ll << 31));
    else if (key == "hello_timeout_s")
      config.hello_timeout = ms(key);
    else if (key == "reply_queue_bytes")
      config.reply_queue_bytes = bytes(key);
    else if (key == "reply_queue_bytes_per_address")
      config.reply_queue_bytes_per_address = bytes(key);
    else if (key == "write_stall_timeout_s")
      config.write_stall_timeout = ms(key);
    else if (key == "http_max_body_bytes")
      config.http_max_body_bytes = bytes(key);
    else if (key == "http_request_timeout_s")
      config.http_request_timeout = ms(key);
    else if (key == "http_max_connections")
      config.http_max_connections = bytes(key);
    else
      throw invalid(path.string() + ": unknown setting '" + key + "'");
  }
}

}  // namespace flocke::server
