// The queue of simulation training jobs. A worker claims a job and holds it by a lease
// it renews with its progress; when a worker dies its lease runs out and the job is
// claimed again. Only the lease holder can report progress or finish the job.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "proto/error.h"
#include "storage/registry_options.h"

namespace flocke::storage {

class Database;

enum class JobStatus { kQueued, kRunning, kSucceeded, kFailed, kCancelled };
std::string_view job_status_name(JobStatus status);

struct JobInfo {
  std::int64_t id = 0;
  std::string brain;
  std::string spec_json;  // what to run: body, scene, steps, seed (the server's schema)
  JobStatus status = JobStatus::kQueued;
  double progress = 0.0;     // [0, 1]
  std::string base_version;  // the brain version the job starts from ("" = fresh)
  std::string result_version;
  std::string error;
  std::string worker;
  std::int64_t lease_expires_unix_ms = 0;
  int attempts = 0;  // claims so far
  std::int64_t created_unix_ms = 0;
};

class JobQueue {
 public:
  // Made by BrainRegistry, on its connection, clock and limits (jobs()).
  JobQueue(Database& db, Clock clock, const RegistryLimits& limits);

  std::int64_t submit(std::string_view brain, std::string_view spec_json,
                      std::string_view base_version);
  // The oldest queued job, or a running one whose lease has expired; nullopt if none.
  std::optional<JobInfo> claim(std::string_view worker, std::chrono::milliseconds lease);
  // Renews the lease and records progress; kConflict if `worker` no longer holds the job.
  void heartbeat(std::int64_t job, std::string_view worker, double progress,
                 std::chrono::milliseconds lease);
  void succeed(std::int64_t job, std::string_view worker, std::string_view result_version);
  void fail(std::int64_t job, std::string_view worker, std::string_view error);
  // The holder gives the job back (a server shutting down): queued again, its progress
  // reset, to be claimed again at once rather than when the lease runs out.
  void release(std::int64_t job, std::string_view worker);
  // A queued or running job stops being handed out; its worker's next heartbeat fails.
  void cancel(std::int64_t job);

  JobInfo info(std::int64_t job);
  std::vector<JobInfo> list();  // newest first

 private:
  void require_holder(std::int64_t job, std::string_view worker);
  Database& db_;
  Clock now_;
  RegistryLimits limits_;
};

}  // namespace flocke::storage
