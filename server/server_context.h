// What every part of a running server shares: its settings, the store (a pool of
// registries), the watch hub, who of the fleet is here, the metrics, the ingest thread, the
// connection caps, the wrong-token throttle and the job runner.
#pragma once

#include <atomic>
#include <chrono>
#include <filesystem>

#include "server/connection_limits.h"
#include "server/fleet_presence.h"
#include "server/frame_ingest.h"
#include "server/http/web_sessions.h"
#include "server/login_throttle.h"
#include "server/memory_trim.h"
#include "server/metrics.h"
#include "server/server_config.h"
#include "server/watch_hub.h"
#include "storage/registry_pool.h"

namespace flocke::server {

// What the request handlers need of the job runner.
class JobControl {
 public:
  virtual ~JobControl() = default;
  virtual void job_submitted() = 0;
  virtual void job_cancelled(std::int64_t job) = 0;
};

struct ServerContext {
  ServerContext(ServerConfig settings, storage::RegistryOptions store_options);

  ServerConfig config;
  std::filesystem::path store_path;
  storage::RegistryPool pool;
  WatchHub hub;
  FleetPresence presence{hub};
  WebSessions web_sessions;  // who is logged in to the dashboard
  Metrics metrics;
  FrameIngest ingest;
  ConnectionLimits connection_limits;
  LoginThrottle logins;
  std::atomic<int> connection_objects{0};  // every Connection alive, refused ones too
  std::atomic<int> refusals_open{0};       // refused connections still saying why
  JobControl* jobs = nullptr;              // set once the runner exists
  MemoryTrim* memory_trim = nullptr;       // set by the server (none in the fuzz target)
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();

  double uptime_s() const;
  // The store file and its WAL, as they stand on disk.
  std::uint64_t store_bytes() const;
};

struct JobCounts {
  std::uint32_t queued = 0;
  std::uint32_t running = 0;
};
JobCounts count_jobs(storage::BrainRegistry& registry);

// The registry options the server opens its store with: core's check_brain_state on
// every pushed state, so nothing a brain cannot restore is stored.
storage::RegistryOptions server_store_options();

}  // namespace flocke::server
