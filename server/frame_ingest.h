// Group commit of telemetry: every connection hands its frame batches here, and one
// thread writes all that are waiting in one transaction (one fsync), then acknowledges
// each. Many robots at 50 Hz cost a few fsyncs a second instead of one per batch.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "proto/error.h"
#include "proto/frame.pb.h"
#include "storage/registry_pool.h"
#include "storage/session_log.h"

namespace flocke::server {

class Metrics;
class WatchHub;

class FrameIngest {
 public:
  // Called on the ingest thread once the batch is durable (stored: false for a resend)
  // or refused (error).
  using Done = std::function<void(bool stored, const std::optional<Error>& error)>;

  FrameIngest(storage::RegistryPool& pool, Metrics& metrics, WatchHub& hub);
  ~FrameIngest();  // stop()
  FrameIngest(const FrameIngest&) = delete;
  FrameIngest& operator=(const FrameIngest&) = delete;

  void submit(std::int64_t session, std::shared_ptr<const proto::FrameBatch> batch, Done done);
  // Writes what is waiting, then ends the thread; later submits fail as unavailable.
  void stop();

 private:
  struct Pending {
    std::int64_t session;
    std::shared_ptr<const proto::FrameBatch> batch;
    Done done;
  };
  void run();
  // Counts the frames of `spans` and gives them to the batch's watchers.
  void publish_new_frames(std::int64_t session, const proto::FrameBatch& batch,
                          const std::vector<storage::FrameSpan>& spans);

  // The store's failures among `appends`, logged at most once per kFailureLogInterval
  // (ingest thread only).
  void log_failed_writes(const std::vector<storage::BatchAppend>& appends);
  static constexpr std::chrono::seconds kFailureLogInterval{10};

  storage::RegistryPool& pool_;
  Metrics& metrics_;
  WatchHub& hub_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Pending> queue_;
  bool stopping_ = false;
  std::chrono::steady_clock::time_point last_failure_log_{};
  std::size_t failed_batches_unlogged_ = 0;
  std::thread thread_;
};

}  // namespace flocke::server
