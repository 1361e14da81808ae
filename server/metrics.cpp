// Prometheus text exposition (version 0.0.4) of the server's metrics.
#include "server/metrics.h"

#include <fmt/core.h>

namespace flocke::server {

void Metrics::observe_ack_latency(double seconds) {
  std::size_t bucket = 0;
  while (bucket < kAckBucketsS.size() && seconds > kAckBucketsS[bucket]) ++bucket;
  ack_buckets_[bucket].fetch_add(1, std::memory_order_relaxed);
  ack_count_.fetch_add(1, std::memory_order_relaxed);
  ack_sum_us_.fetch_add(static_cast<std::uint64_t>(seconds * 1e6), std::memory_order_relaxed);
}

std::string Metrics::prometheus_text(const Gauges& g, const ServerConfig& limits) const {
  std::string out;
  const auto metric = [&](const char* name, const char* type, const char* help, auto value) {
    out += fmt::format("# HELP {} {}\n# TYPE {} {}\n{} {}\n", name, help, name, type, name, value);
  };
  const auto load = [](const auto& a) { return a.load(std::memory_order_relaxed); };
  metric("flocke_connections", "gauge", "Open client connections.", load(connections));
  metric("flocke_connections_total", "counter", "Connections accepted.", load(connections_total));
  metric("flocke_live_sessions", "gauge", "Sessions that are live.", g.live_sessions);
  metric("flocke_frames_received_total", "counter", "Telemetry frames stored.", load(frames_in));
  metric("flocke_frame_batches_total", "counter", "Frame batches stored.", load(batches_in));
  metric("flocke_frame_batches_resent_total", "counter",
         "Frame batches received again and stored once.", load(batches_resent));
  metric("flocke_pushes_total", "counter", "Brain pushes.", load(pushes));
  metric("flocke_pulls_total", "counter", "Brain pulls.", load(pulls));
  metric("flocke_requests_total", "counter", "Requests answered (not Ping or AppendFrames).",
         load(requests));
  metric("flocke_request_errors_total", "counter", "Requests answered with an error.",
         load(request_errors));
  metric("flocke_bad_frames_total", "counter", "Frames that were not a valid Envelope.",
         load(bad_frames));
  metric("flocke_events_skipped_total", "counter", "Events a slow viewer skipped.",
         load(events_skipped));
  metric("flocke_connections_refused_total", "counter",
         "Connections refused over max_connections or max_connections_per_address.",
         load(connections_refused));
  metric("flocke_http_requests_total", "counter", "Requests on the HTTP port.",
         load(http_requests));
  metric("flocke_http_connections", "gauge", "Open HTTP connections.", load(http_connections));
  metric("flocke_live_sockets", "gauge", "Dashboards' live WebSockets open.", load(live_sockets));
  metric("flocke_failed_logins_total", "counter", "Hellos refused (a wrong token or version).",
         load(failed_logins));
  metric("flocke_logins_delayed_total", "counter",
         "Hellos that waited because their address had sent wrong tokens.", load(logins_delayed));
  metric("flocke_connections_closed_unread_total", "counter",
         "Connections closed because their replies went unread for write_stall_timeout.",
         load(connections_closed_unread));
  metric("flocke_requests_delayed_total", "counter",
         "Requests that waited while their address's unsent replies were over "
         "reply_queue_bytes_per_address.",
         load(requests_delayed));
  metric("flocke_max_connections", "gauge", "Setting: connections the server holds.",
         limits.max_connections);
  metric("flocke_max_connections_per_address", "gauge",
         "Setting: connections the server holds from one address.",
         limits.max_connections_per_address);
  metric("flocke_max_hello_frame_bytes", "gauge", "Setting: the largest frame before Hello.",
         limits.max_hello_frame_bytes);
  metric("flocke_max_frame_bytes", "gauge", "Setting: the largest frame after Hello.",
         limits.max_frame_bytes);
  metric("flocke_reply_queue_bytes", "gauge",
         "Setting: unsent bytes past which a connection's requests wait.",
         limits.reply_queue_bytes);
  metric("flocke_reply_queue_bytes_per_address", "gauge",
         "Setting: unsent reply bytes of one address past which its requests wait.",
         limits.reply_queue_bytes_per_address);
  metric("flocke_viewer_queue_bytes", "gauge",
         "Setting: unsent bytes past which a viewer skips events.", limits.viewer_queue_bytes);
  metric("flocke_viewer_queue_bytes_per_address", "gauge",
         "Setting: events queued for one address's viewers past which they skip events.",
         limits.viewer_queue_bytes_per_address);
  metric("flocke_frame_window", "gauge", "Setting: a connection's frame batches being stored.",
         static_cast<std::uint64_t>(limits.frame_window));
  metric("flocke_frame_window_bytes", "gauge", "Setting: ... and their bytes.",
         limits.frame_window_bytes);
  metric("flocke_jobs_queued", "gauge", "Training jobs waiting.", g.queued_jobs);
  metric("flocke_jobs_running", "gauge", "Training jobs running.", g.running_jobs);
  metric("flocke_store_bytes", "gauge", "Size of the store's files.", g.store_bytes);
  metric("flocke_store_checkpoints_total", "counter",
         "Checkpoints of the store's write-ahead log into its file (on the pool's thread).",
         g.store_checkpoints);
  metric("flocke_store_checkpoint_failures_total", "counter",
         "... of which failed (a full disk): the log grows until one succeeds.",
         g.store_checkpoint_failures);
  metric("flocke_uptime_seconds", "gauge", "Seconds since the server started.", g.uptime_s);

  out +=
      "# HELP flocke_batch_ack_seconds From a frame batch received to its ack sent.\n"
      "# TYPE flocke_batch_ack_seconds histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kAckBucketsS.size(); ++i) {
    cumulative += load(ack_buckets_[i]);
    out += fmt::format("flocke_batch_ack_seconds_bucket{{le=\"{}\"}} {}\n", kAckBucketsS[i],
                       cumulative);
  }
  cumulative += load(ack_buckets_[kAckBucketsS.size()]);
  out += fmt::format("flocke_batch_ack_seconds_bucket{{le=\"+Inf\"}} {}\n", cumulative);
  out += fmt::format("flocke_batch_ack_seconds_sum {}\n", load(ack_sum_us_) / 1e6);
  out += fmt::format("flocke_batch_ack_seconds_count {}\n", load(ack_count_));
  return out;
}

}  // namespace flocke::server
