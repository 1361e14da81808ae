// The job queue with leases.
#include "storage/job_queue.h"

#include <cmath>

#include "storage/brain_registry.h"
#include "storage/internal/database.h"
#include "storage/internal/lookups.h"

namespace flocke::storage {
namespace {

JobStatus status_from(std::string_view name) {
  for (JobStatus s : {JobStatus::kQueued, JobStatus::kRunning, JobStatus::kSucceeded,
                      JobStatus::kFailed, JobStatus::kCancelled}) {
    if (job_status_name(s) == name) return s;
  }
  throw Error(ErrorKind::kCorrupt, "unknown job status '" + std::string(name) + "'");
}

constexpr const char* kJobColumns =
    "SELECT j.id, b.name, j.spec, j.status, j.progress, coalesce(j.base_version, ''), "
    "coalesce(j.result_version, ''), "
    "j.error, j.worker, j.lease_expires_ms, j.attempts, j.created_ms FROM jobs j JOIN brains b ON "
    "b.id = j.brain_id ";

JobInfo read_job(Statement& q) {
  JobInfo j;
  j.id = q.column_int(0);
  j.brain = q.column_text(1);
  j.spec_json = q.column_text(2);
  j.status = status_from(q.column_text(3));
  j.progress = q.column_double(4);
  j.base_version = q.column_text(5);
  j.result_version = q.column_text(6);
  j.error = q.column_text(7);
  j.worker = q.column_text(8);
  j.lease_expires_unix_ms = q.column_int(9);
  j.attempts = static_cast<int>(q.column_int(10));
  j.created_unix_ms = q.column_int(11);
  return j;
}

// A lease is positive and at most a week, so now + lease cannot overflow.
void require_lease(std::chrono::milliseconds lease) {
  if (lease.count() <= 0 || lease > std::chrono::hours(24 * 7)) {
    throw Error(ErrorKind::kInvalidArgument,
                "a job lease is a positive duration of at most a week");
  }
}

}  // namespace

std::string_view job_status_name(JobStatus status) {
  switch (status) {
    case JobStatus::kQueued: return "queued";
    case JobStatus::kRunning: return "running";
    case JobStatus::kSucceeded: return "succeeded";
    case JobStatus::kFailed: return "failed";
    case JobStatus::kCancelled: return "cancelled";
  }
  return "?";
}

JobQueue::JobQueue(Database& db, Clock clock, const RegistryLimits& limits)
    : db_(db), now_(std::move(clock)), limits_(limits) {}

std::int64_t JobQueue::submit(std::string_view brain, std::string_view spec_json,
                              std::string_view base_version) {
  const auto use = db_.use();
  require_json_object("a job spec", spec_json, limits_.max_json_bytes);
  WriteTransaction tx(db_);
  const std::int64_t brain_id = brain_id_by_name(db_, brain);
  if (!base_version.empty()) require_version_of(db_, brain_id, brain, base_version);
  auto q = db_.prepare(
      "INSERT INTO jobs (brain_id, spec, status, base_version, created_ms, updated_ms) VALUES (?, "
      "?, 'queued', ?, ?, ?)");
  q.bind(1, brain_id).bind(2, spec_json);
  if (base_version.empty()) {
    q.bind_null(3);
  } else {
    q.bind(3, base_version);
  }
  const std::int64_t now = now_();
  q.bind(4, now).bind(5, now).run();
  const std::int64_t id = db_.last_insert_id();
  tx.commit();
  return id;
}

std::optional<JobInfo> JobQueue::claim(std::string_view worker, std::chrono::milliseconds lease) {
  const auto use = db_.use();
  require_lease(lease);
  require_name("worker", worker);
  WriteTransaction tx(db_);
  const std::int64_t now = now_();
  auto pick = db_.prepare(
      "SELECT id FROM jobs WHERE status = 'queued' OR (status = 'running' AND lease_expires_ms < "
      "?) ORDER BY id LIMIT 1");
  pick.bind(1, now);
  if (!pick.step()) return std::nullopt;
  const std::int64_t id = pick.column_int(0);
  auto take = db_.prepare(
      "UPDATE jobs SET status = 'running', worker = ?, lease_expires_ms = ?, attempts = attempts + "
      "1, updated_ms = ? "
      "WHERE id = ?");
  take.bind(1, worker).bind(2, now + lease.count()).bind(3, now).bind(4, id).run();
  tx.commit();
  return info(id);
}

void JobQueue::require_holder(std::int64_t job, std::string_view worker) {
  auto q = db_.prepare("SELECT status, worker, lease_expires_ms FROM jobs WHERE id = ?");
  q.bind(1, job);
  if (!q.step()) throw Error(ErrorKind::kNotFound, "no job " + std::to_string(job));
  if (q.column_text(0) != "running" || q.column_text(1) != worker) {
    throw Error(ErrorKind::kConflict,
                "job " + std::to_string(job) + " is " + q.column_text(0) +
                    (q.column_text(0) == "running" ? " on worker '" + q.column_text(1) + "'" : "") +
                    ", not held by '" + std::string(worker) + "'");
  }
  if (q.column_int(2) < now_()) {
    throw Error(ErrorKind::kConflict, "job " + std::to_string(job) + ": the lease of '" +
                                          std::string(worker) + "' has expired");
  }
}

void JobQueue::heartbeat(std::int64_t job, std::string_view worker, double progress,
                         std::chrono::milliseconds lease) {
  const auto use = db_.use();
  if (!std::isfinite(progress)) {
    throw Error(ErrorKind::kInvalidArgument,
                "job " + std::to_string(job) + ": progress is a number in [0, 1]");
  }
  require_lease(lease);
  WriteTransaction tx(db_);
  require_holder(job, worker);
  auto q = db_.prepare(
      "UPDATE jobs SET progress = ?, lease_expires_ms = ?, updated_ms = ? WHERE id = ?");
  const std::int64_t now = now_();
  q.bind(1, std::clamp(progress, 0.0, 1.0))
      .bind(2, now + lease.count())
      .bind(3, now)
      .bind(4, job)
      .run();
  tx.commit();
}

void JobQueue::succeed(std::int64_t job, std::string_view worker, std::string_view result_version) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  require_holder(job, worker);
  auto v = db_.prepare(
      "SELECT 1 FROM versions v JOIN jobs j ON j.brain_id = v.brain_id WHERE v.id = ? AND j.id = "
      "?");
  v.bind(1, result_version).bind(2, job);
  if (!v.step())
    throw Error(ErrorKind::kNotFound, "job " + std::to_string(job) + ": its brain has no version " +
                                          std::string(result_version));
  auto q = db_.prepare(
      "UPDATE jobs SET status = 'succeeded', progress = 1, result_version = ?, updated_ms = ? "
      "WHERE id = ?");
  q.bind(1, result_version).bind(2, now_()).bind(3, job).run();
  tx.commit();
}

void JobQueue::fail(std::int64_t job, std::string_view worker, std::string_view error) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  require_holder(job, worker);
  auto q = db_.prepare("UPDATE jobs SET status = 'failed', error = ?, updated_ms = ? WHERE id = ?");
  // A long error is cut rather than refused: the failure itself must be recorded.
  const std::string kept = error.size() <= limits_.max_message_bytes
                               ? std::string(error)
                               : std::string(error.substr(0, limits_.max_message_bytes)) + "...";
  q.bind(1, kept).bind(2, now_()).bind(3, job).run();
  tx.commit();
}

void JobQueue::release(std::int64_t job, std::string_view worker) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  require_holder(job, worker);
  auto q = db_.prepare(
      "UPDATE jobs SET status = 'queued', worker = '', progress = 0, lease_expires_ms = 0, "
      "updated_ms = ? WHERE id = ?");
  q.bind(1, now_()).bind(2, job).run();
  tx.commit();
}

void JobQueue::cancel(std::int64_t job) {
  const auto use = db_.use();
  WriteTransaction tx(db_);
  auto q = db_.prepare(
      "UPDATE jobs SET status = 'cancelled', updated_ms = ? WHERE id = ? AND status IN ('queued', "
      "'running')");
  q.bind(1, now_()).bind(2, job).run();
  if (db_.changes() != 1) {
    const JobInfo j = info(job);  // kNotFound for an unknown job
    throw Error(ErrorKind::kInvalidArgument,
                "job " + std::to_string(job) + " has " + std::string(job_status_name(j.status)));
  }
  tx.commit();
}

JobInfo JobQueue::info(std::int64_t job) {
  const auto use = db_.use();
  auto q = db_.prepare(std::string(kJobColumns) + "WHERE j.id = ?");
  q.bind(1, job);
  if (!q.step()) throw Error(ErrorKind::kNotFound, "no job " + std::to_string(job));
  return read_job(q);
}

std::vector<JobInfo> JobQueue::list() {
  const auto use = db_.use();
  auto q = db_.prepare(std::string(kJobColumns) + "ORDER BY j.id DESC");
  std::vector<JobInfo> out;
  while (q.step()) out.push_back(read_job(q));
  return out;
}

}  // namespace flocke::storage
