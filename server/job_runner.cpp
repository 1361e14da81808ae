// One job: claim, brain, world, training loop with telemetry and progress, push, end.
#include "server/job_runner.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <optional>

#include "core/ablation.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "core/telemetry_frame.h"
#include "models/brain_defaults.h"
#include "models/mujoco_body.h"
#include "models/training.h"
#include "server/job_spec.h"
#include "server/log_text.h"

namespace flocke::server {
namespace {

// Thrown from inside the training loop to leave it.
struct JobStopped {
  bool shutdown;  // else cancelled
};

constexpr auto kHeartbeatEvery = std::chrono::milliseconds(1000);

std::string summary_json(const TrainingSummary& s, const JobSpec& spec) {
  const auto finite = [](double v) { return std::isfinite(v) ? v : 0.0; };
  nlohmann::ordered_json j;
  j["steps"] = s.steps;
  j["distance_m"] = finite(s.distance_m);
  j["falls"] = s.falls;
  j["upright_streak"] = s.upright_streak;
  j["competence"] = finite(s.competence);
  j["cpg_weight"] = finite(s.cpg_weight);
  j["mean_da"] = finite(s.mean_da);
  j["resets"] = s.resets;
  j["scene"] = spec.scene;
  j["course"] = spec.course;
  j["seed"] = spec.seed;
  j["without"] = spec.without;
  j["steps_per_second"] = finite(s.steps_per_second);
  return j.dump();
}

proto::Event progress_event(std::int64_t job, const std::string& status, long step, long steps,
                            const TrainingSummary* s, const Brain* brain) {
  proto::Event event;
  auto* p = event.mutable_job_progress();
  p->set_job_id(job);
  p->set_status(status);
  p->set_step(step);
  p->set_steps(steps);
  p->set_progress(steps > 0 ? static_cast<double>(step) / static_cast<double>(steps) : 0.0);
  if (s) {
    p->set_distance_m(s->distance_m);
    p->set_falls(s->falls);
  }
  if (brain) {
    p->set_competence(brain->gate().competence());
    p->set_cpg_weight(brain->gate().cpg_weight());
  }
  return event;
}

}  // namespace

JobRunner::JobRunner(ServerContext& context, int workers) : context_(context) {
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { work(i); });
}

JobRunner::~JobRunner() { stop(); }

void JobRunner::job_submitted() { wake_.notify_all(); }

void JobRunner::job_cancelled(std::int64_t job) {
  std::lock_guard lock(mutex_);
  cancelled_.insert(job);
}

bool JobRunner::cancelled(std::int64_t job) {
  std::lock_guard lock(mutex_);
  return cancelled_.count(job) > 0;
}

void JobRunner::stop() {
  stopping_ = true;
  wake_.notify_all();
  for (auto& t : threads_) {
    if (t.joinable()) t.join();
  }
  threads_.clear();
}

void JobRunner::work(int index) {
  const std::string worker = "server-" + std::to_string(::getpid()) + "-" + std::to_string(index);
  while (!stopping_) {
    std::optional<storage::JobInfo> job;
    try {
      auto reg = context_.pool.acquire();
      job = reg->jobs().claim(worker, context_.config.job_lease);
    } catch (const std::exception& e) {
      spdlog::error("job runner: cannot claim a job: {}", e.what());
    }
    if (!job) {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_.load(); });
      continue;
    }
    run_job(*job, worker);
  }
}

void JobRunner::run_job(const storage::JobInfo& job, const std::string& worker) {
  const std::int64_t id = job.id;
  spdlog::info("job {}: {} (attempt {}) on {}", id, log_text(job.spec_json, 1000), job.attempts,
               worker);
  auto reg = context_.pool.acquire();
  storage::SessionLog& sessions = reg->sessions();
  std::int64_t session = 0;
  auto last_heartbeat = std::chrono::steady_clock::now();
  JobSpec spec;
  try {
    // A session an earlier attempt left live (its worker died) ends as aborted.
    storage::SessionFilter earlier;
    earlier.robot = job_robot_name(id);
    earlier.live_only = true;
    for (const auto& s : sessions.list(earlier))
      sessions.end(s.id, storage::SessionStatus::kAborted, "", R"({"reason": "attempt lost"})");

    spec = job_spec_from_json(job.spec_json);
    const BodyDescription description = body_description_by_name(spec.body);
    const SceneKind scene = scene_from_name(spec.scene);
    // The base version's topology (or the body's own for a fresh brain), the job's arms off.
    std::optional<proto::BrainState> base;
    if (!job.base_version.empty()) base = reg->checkout(job.base_version);
    BrainChoice choice;
    if (base) choice.preset = base->topology_preset();
    choice.seed = spec.seed;
    BrainConfig brain_config = default_brain_config(description, choice);
    for (const auto& m : spec.without) disable_mechanism(brain_config, m);
    std::optional<Brain> brain;
    if (base) {
      brain.emplace(restore_brain(*base, brain_config));
    } else {
      brain.emplace(brain_config);
    }
    const auto models = models_directory();
    MujocoBody body(World::load(models / description.file, models / scene_file(scene)),
                    description);
    session =
        sessions.start(job.brain, job_robot_name(id), storage::SessionKind::kSim, job.base_version);

    proto::FrameBatch batch;
    bool watched = false;  // somebody watches the job's session: its frames carry spikes
    const auto flush = [&] {
      if (batch.frames_size() == 0) return;
      sessions.append(session, batch);
      context_.hub.publish_frames(session, batch);
      batch.Clear();
    };
    TrainingConfig config;
    config.scene = scene;
    config.course = course_from_name(spec.course);
    config.steps = spec.steps;
    config.seed = spec.seed;
    // Every 100 steps: a cancel is seen, the lease renewed and watchers told, however
    // long the run (the loop's own progress reports come every 1 % of it).
    TrainingSummary latest;
    const auto tick = [&](long step) {
      if (cancelled(id)) throw JobStopped{false};
      const auto now = std::chrono::steady_clock::now();
      if (now - last_heartbeat < kHeartbeatEvery) return;
      // Fails (kConflict) once the job was cancelled elsewhere or its lease taken over.
      reg->jobs().heartbeat(id, worker, static_cast<double>(step) / spec.steps,
                            context_.config.job_lease);
      last_heartbeat = now;
      context_.hub.publish_job(
          id, progress_event(id, "running", step, spec.steps, &latest, &*brain), false);
    };
    config.observer = [&](long step, const Sensors& s, const MotorCommand& command, const Brain& b,
                          const MujocoBody& m, bool episode_reset) {
      if (stopping_) throw JobStopped{true};
      if (step % 100 == 0) tick(step);
      if (batch.frames_size() == 0) {
        batch.set_first_sequence(static_cast<std::uint64_t>(step));
        watched = context_.hub.session_watchers(session) > 0;  // once a batch
      }
      proto::Frame* frame = batch.add_frames();
      StepExtras extras;
      extras.episode_reset = episode_reset;
      extras.has_position = true;
      extras.x_m = m.x();
      extras.y_m = m.y();
      extras.with_spikes = watched;
      fill_step_frame(static_cast<std::uint64_t>(step), m.time_s(), s, command, b, extras, *frame);
      if (batch.frames_size() >= context_.config.job_frames_per_batch) flush();
    };
    brain->begin_session();
    const TrainingSummary summary = run_training(
        *brain, body, config, [&](long step, long steps, const TrainingSummary& so_far) {
          latest = so_far;
          context_.hub.publish_job(id, progress_event(id, "running", step, steps, &so_far, &*brain),
                                   false);
        });
    flush();
    brain->end_session();
    if (cancelled(id)) throw JobStopped{false};

    storage::PushOptions push;
    push.parent = job.base_version;
    push.author = storage::Author{storage::AuthorKind::kJob, job_robot_name(id)};
    push.message = "job " + std::to_string(id) + ": " + spec.scene + ", " +
                   std::to_string(spec.steps) + " steps";
    push.session = session;
    push.branch_on_conflict = job_robot_name(id);  // head moved on meanwhile: kept as a branch
    const auto pushed = reg->push(job.brain, save_brain_state(*brain), push);
    sessions.end(session, storage::SessionStatus::kEnded, pushed.version.id,
                 summary_json(summary, spec));
    reg->jobs().succeed(id, worker, pushed.version.id);
    spdlog::info("job {}: succeeded as version {} ({})", id, pushed.version.id.substr(0, 12),
                 pushed.ref.empty() ? "no ref moved" : "ref " + pushed.ref);
    context_.hub.end_session_watch(session, "ended");
    context_.hub.publish_job(
        id, progress_event(id, "succeeded", spec.steps, spec.steps, &summary, &*brain), false);
  } catch (const JobStopped& stop) {
    try {
      if (session != 0)
        sessions.end(
            session, storage::SessionStatus::kAborted, "",
            stop.shutdown ? R"({"reason": "server shutdown"})" : R"({"reason": "cancelled"})");
      if (stop.shutdown) reg->jobs().release(id, worker);
    } catch (const std::exception& e) {
      spdlog::warn("job {}: while stopping: {}", id, e.what());
    }
    if (session != 0) context_.hub.end_session_watch(session, "aborted");
    spdlog::info("job {}: {}", id, stop.shutdown ? "released (server shutdown)" : "cancelled");
    context_.hub.publish_job(
        id,
        progress_event(id, stop.shutdown ? "queued" : "cancelled", 0, spec.steps, nullptr, nullptr),
        false);
  } catch (const std::exception& e) {
    spdlog::warn("job {}: failed: {}", id, log_text(e.what()));
    try {
      if (session != 0)
        sessions.end(session, storage::SessionStatus::kAborted, "", R"({"reason": "failed"})");
      reg->jobs().fail(id, worker, e.what());
    } catch (const std::exception& inner) {
      // Cancelled meanwhile (the heartbeat's conflict): the cancel is the record.
      spdlog::info("job {}: not marked failed: {}", id, inner.what());
    }
    if (session != 0) context_.hub.end_session_watch(session, "aborted");
    context_.hub.publish_job(
        id,
        progress_event(id, std::string(storage::job_status_name(reg->jobs().info(id).status)), 0,
                       spec.steps, nullptr, nullptr),
        false);
  }
  proto::Event ended;
  ended.mutable_watch_ended()->set_reason(
      std::string(storage::job_status_name(reg->jobs().info(id).status)));
  context_.hub.publish_job(id, ended, true);
  std::lock_guard lock(mutex_);
  cancelled_.erase(id);
}

}  // namespace flocke::server
