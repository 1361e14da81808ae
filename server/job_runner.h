// Training jobs on --workers threads: each claims a job from the queue, runs the models
// training loop in MuJoCo with the job's brain (its base version, or fresh), records a
// sim session with every frame, streams progress to watchers, and ends with a new
// version (or, failed or cancelled, with its error and no version). A job that a
// shutdown interrupts is released to the queue; one whose worker died is claimed again
// when its lease runs out.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "server/server_context.h"

namespace flocke::server {

class JobRunner : public JobControl {
 public:
  JobRunner(ServerContext& context, int workers);
  ~JobRunner() override;  // stop()
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  void job_submitted() override;
  void job_cancelled(std::int64_t job) override;
  // Interrupts running jobs (released to the queue) and joins the workers.
  void stop();

 private:
  void work(int index);
  void run_job(const storage::JobInfo& job, const std::string& worker);
  bool cancelled(std::int64_t job);

  ServerContext& context_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::set<std::int64_t> cancelled_;
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> threads_;
};

}  // namespace flocke::server
