// The server's counters and the batch-ack latency histogram, written by the network and
// storage threads (relaxed atomics: figures, not synchronisation) and read by /metrics in
// the Prometheus text format.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "server/server_config.h"

namespace flocke::server {

class Metrics {
 public:
  // Upper bounds of the latency buckets, seconds (Prometheus "le"); +Inf is implied.
  static constexpr std::array<double, 12> kAckBucketsS = {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02,
                                                          0.05,   0.1,   0.2,   0.5,   1.0,  5.0};

  void observe_ack_latency(double seconds);

  std::atomic<std::int64_t> connections{0};
  std::atomic<std::uint64_t> connections_total{0};
  std::atomic<std::uint64_t> frames_in{0};
  std::atomic<std::uint64_t> batches_in{0};
  std::atomic<std::uint64_t> batches_resent{0};
  std::atomic<std::uint64_t> pushes{0};
  std::atomic<std::uint64_t> pulls{0};
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> request_errors{0};
  std::atomic<std::uint64_t> bad_frames{0};
  std::atomic<std::uint64_t> events_skipped{0};
  std::atomic<std::uint64_t> connections_refused{0};        // over max_connections(_per_address)
  std::atomic<std::uint64_t> failed_logins{0};              // Hellos refused
  std::atomic<std::uint64_t> logins_delayed{0};             // Hellos that waited for their address
  std::atomic<std::uint64_t> connections_closed_unread{0};  // write_stall_timeout
  std::atomic<std::uint64_t> requests_delayed{0};           // reply_queue_bytes_per_address
  std::atomic<std::uint64_t> http_requests{0};              // on the HTTP port
  std::atomic<std::int64_t> http_connections{0};
  std::atomic<std::int64_t> live_sockets{0};  // dashboards' WebSockets open

  // Gauges the server fills in when it is scraped.
  struct Gauges {
    std::int64_t live_sessions = 0;
    std::int64_t queued_jobs = 0;
    std::int64_t running_jobs = 0;
    std::int64_t store_bytes = 0;
    std::int64_t store_checkpoints = 0;  // the pool's WAL checkpoints (registry_pool.h)
    std::int64_t store_checkpoint_failures = 0;
    double uptime_s = 0;
  };
  // `limits`: the settings a hostile client meets, shown beside what they count.
  std::string prometheus_text(const Gauges& gauges, const ServerConfig& limits) const;

 private:
  std::array<std::atomic<std::uint64_t>, kAckBucketsS.size() + 1> ack_buckets_{};
  std::atomic<std::uint64_t> ack_count_{0};
  std::atomic<std::uint64_t> ack_sum_us_{0};
};

}  // namespace flocke::server
