// The ingest thread: drain, write in one transaction, acknowledge, fan out to watchers.
#include "server/frame_ingest.h"

#include <vector>

#include <spdlog/spdlog.h>

#include "server/metrics.h"
#include "server/watch_hub.h"

namespace flocke::server {
namespace {
// One transaction holds at most this many batches, so acks of the first do not wait
// behind an unbounded write.
constexpr std::size_t kMaxBatchesPerCommit = 2000;
}  // namespace

FrameIngest::FrameIngest(storage::RegistryPool& pool, Metrics& metrics, WatchHub& hub)
    : pool_(pool), metrics_(metrics), hub_(hub), thread_([this] { run(); }) {}

FrameIngest::~FrameIngest() { stop(); }

void FrameIngest::publish_new_frames(std::int64_t session, const proto::FrameBatch& batch,
                                     const std::vector<storage::FrameSpan>& spans) {
  for (const storage::FrameSpan& span : spans) {
    metrics_.frames_in.fetch_add(static_cast<std::uint64_t>(span.to - span.from),
                                 std::memory_order_relaxed);
    if (span.from == 0 && span.to == batch.frames_size()) {
      hub_.publish_frames(session, batch);  // the whole batch was new: no copy
      continue;
    }
    // Part of a resend: watchers get the frames they have not had, once.
    proto::FrameBatch part;
    part.set_first_sequence(batch.frames(span.from).sequence());
    for (int i = span.from; i < span.to; ++i) *part.add_frames() = batch.frames(i);
    hub_.publish_frames(session, part);
  }
}

void FrameIngest::log_failed_writes(const std::vector<storage::BatchAppend>& appends) {
  // The store's failures (kIo: a full disk, a read-only file), not a client's bad batch.
  // A full disk fails every commit: one line per kFailureLogInterval, with the count.
  const storage::BatchAppend* first = nullptr;
  for (const auto& a : appends) {
    if (!a.error || a.error->kind() != ErrorKind::kIo) continue;
    if (!first) first = &a;
    ++failed_batches_unlogged_;
  }
  if (!first) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_failure_log_ < kFailureLogInterval) return;
  last_failure_log_ = now;
  spdlog::error("cannot store {} frame batches: {} (their robots keep them and send them again)",
                failed_batches_unlogged_, first->error->what());
  failed_batches_unlogged_ = 0;
}

void FrameIngest::submit(std::int64_t session, std::shared_ptr<const proto::FrameBatch> batch,
                         Done done) {
  {
    std::lock_guard lock(mutex_);
    if (!stopping_) {
      queue_.push_back(Pending{session, std::move(batch), std::move(done)});
      wake_.notify_one();
      return;
    }
  }
  done(false, Error(ErrorKind::kUnavailable, "the server is shutting down"));
}

void FrameIngest::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
    wake_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
}

void FrameIngest::run() {
  std::vector<Pending> taken;
  std::vector<storage::BatchAppend> appends;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything written
      while (!queue_.empty() && taken.size() < kMaxBatchesPerCommit) {
        taken.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    appends.clear();
    for (const Pending& p : taken) {
      storage::BatchAppend a;
      a.session = p.session;
      a.batch = p.batch.get();
      appends.push_back(std::move(a));
    }
    try {
      auto registry = pool_.acquire();
      registry->sessions().append_all(appends);
    } catch (const Error& e) {
      for (auto& a : appends) a.error = e;
    } catch (const std::exception& e) {
      for (auto& a : appends)
        a.error = Error(ErrorKind::kInternal, std::string("inside the server: ") + e.what());
    }
    log_failed_writes(appends);
    for (std::size_t i = 0; i < taken.size(); ++i) {
      const storage::BatchAppend& a = appends[i];
      if (!a.error) {
        if (a.stored) {
          metrics_.batches_in.fetch_add(1, std::memory_order_relaxed);
          publish_new_frames(taken[i].session, *taken[i].batch, a.new_frames);
        } else {
          metrics_.batches_resent.fetch_add(1, std::memory_order_relaxed);
        }
      }
      taken[i].done(a.stored, a.error);
    }
    taken.clear();
  }
}

}  // namespace flocke::server
