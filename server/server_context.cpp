// The shared server state: the store it opens, and the figures status and /metrics read.
#include "server/server_context.h"

#include "core/brain_state.h"

namespace flocke::server {

ServerContext::ServerContext(ServerConfig settings, storage::RegistryOptions store_options)
    : config(std::move(settings)),
      store_path(config.data_dir / "registry.db"),
      pool(store_path, std::move(store_options)),
      ingest(pool, metrics, hub),
      connection_limits(config.max_connections, config.max_connections_per_address) {}

double ServerContext::uptime_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

std::uint64_t ServerContext::store_bytes() const {
  std::uint64_t bytes = 0;
  for (const char* suffix : {"", "-wal"}) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(store_path.string() + suffix, ec);
    if (!ec) bytes += size;
  }
  return bytes;
}

JobCounts count_jobs(storage::BrainRegistry& registry) {
  JobCounts counts;
  for (const auto& j : registry.jobs().list()) {
    counts.queued += j.status == storage::JobStatus::kQueued;
    counts.running += j.status == storage::JobStatus::kRunning;
  }
  return counts;
}

storage::RegistryOptions server_store_options() {
  storage::RegistryOptions options;
  options.check_state = [](const proto::BrainState& state) { check_brain_state(state); };
  return options;
}

}  // namespace flocke::server
