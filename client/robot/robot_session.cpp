// Robot sessions online and offline, and the upload of offline ones. An offline folder:
//   brain.pb            the brain as it stands (the last session's end)
//   origin              "<brain>\n<version>\n": the server version brain.pb was pulled as
//   sessions/NNNN/      one per offline session, in order:
//     meta.json         its start: fresh (seed, body, preset) or the brain file
//     frames.log        every frame (a telemetry file)
//     end.pb, summary.json   written when it ends
//     uploading         "<session id>": a sync started it (a torn sync is redone)
//     synced            "<version>": uploaded, and the version its brain was pushed as
#include "client/robot/robot_session.h"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

#include <fstream>
#include <optional>
#include <sstream>

#include "client/lib/brain_file.h"
#include "client/lib/env.h"
#include "client/lib/frame_file.h"
#include "client/lib/registry.h"
#include "client/lib/session_stream.h"
#include "core/brain_state.h"

namespace flocke::robot {
namespace {

using Clock = std::chrono::steady_clock;

std::string_view end_name(LoopEnd end) {
  switch (end) {
    case LoopEnd::kCompleted: return "completed";
    case LoopEnd::kStopped: return "stopped";
    case LoopEnd::kStoppedAtOnce: return "stopped at once";
  }
  return "?";
}

void say(const std::function<void(const std::string&)>& log, const std::string& line) {
  if (log) log(line);
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

// The offline folders' files, through the client's one environment.
client::Env& env() { return client::Env::standard(); }

// The brain's body on the server, checked against the one asked for.
std::string brain_body(client::Registry& registry, const std::string& brain,
                       const std::string& asked) {
  const std::string body = registry.brain(brain).body();
  if (!asked.empty() && !body.empty() && asked != body) {
    throw Error(ErrorKind::kInvalidArgument, "brain '" + brain + "' is a " + body +
                                                 " brain, not a " + asked +
                                                 " one: leave --body out or pick another brain");
  }
  return body.empty() ? asked : body;
}

void end_session_aborted(client::Registry& registry, std::int64_t id, const std::string& reason) {
  client::EndSession end(id);
  end.aborted = true;
  end.summary_json = nlohmann::json({{"reason", reason}}).dump();
  registry.end_session(end);
}

// Autosave and the remote stop, between steps.
struct BetweenSteps {
  client::SessionStream* stream = nullptr;
  Brain* brain = nullptr;
  StopFlag* stop = nullptr;
  std::chrono::seconds every{0};
  Clock::time_point last_save = Clock::now();
  const std::function<void(const std::string&)>* log = nullptr;
  long progress_every = 1;
  long steps = 0;

  void operator()(long done) {
    if (stream && stream->stop_requested() && stop->load() == 0) {
      stop->store(1);
      say(*log, "the server asked this session to stop: standing, pushing the brain");
    }
    if (stream && every.count() > 0 && Clock::now() - last_save >= every) {
      last_save = Clock::now();
      stream->autosave(save_brain_state(*brain), "autosave at step " + std::to_string(done));
      say(*log, fmt::format("autosave at step {}", done));
    }
    if (done % progress_every == 0) {
      say(*log, fmt::format("step {}/{}: competence {:.3f}, CPG weight {:.3f}", done, steps,
                            brain->gate().competence(), brain->gate().cpg_weight()));
    }
  }
};

}  // namespace

nlohmann::ordered_json session_summary(const SessionFigures& f, const RobotSessionOptions& o,
                                       const std::string& start_version, const BrainCounters& prior,
                                       const BrainCounters& after, const RobotBackend& backend) {
  nlohmann::ordered_json s;
  s["start"] = o.fresh ? std::string("fresh") : start_version;
  if (o.fresh) s["fresh_seed"] = o.brain_spec.fresh_seed;
  s["body"] = o.brain_spec.body;
  if (!o.brain_spec.preset.empty()) s["preset"] = o.brain_spec.preset;
  s["cpg"] = std::string(cpg_kind_name(o.brain_spec.cpg));
  s["end"] = end_name(f.end);
  s["steps"] = f.steps;
  s["seconds"] = f.seconds;
  s["rate_hz"] = o.loop.rate_hz;
  s["initial_competence"] = f.initial_competence;
  s["initial_cpg_weight"] = f.initial_cpg_weight;
  s["steps_to_competence"] = f.steps_to_competence;
  s["final_competence"] = f.final_competence;
  s["final_cpg_weight"] = f.final_cpg_weight;
  s["peak_firing_rate"] = f.peak_firing_rate;
  s["mean_da"] = f.mean_da;
  s["distance_m"] = f.distance_m;
  s["falls"] = f.falls;
  s["distance_first_2000_m"] = f.distance_first_window_m;
  s["falls_first_2000"] = f.falls_first_window;
  s["actor_share"] = f.actor_share;
  s["episode_resets"] = f.episode_resets;
  s["missing_readings"] = f.missing_readings;
  s["prior_steps"] = prior.total_steps;
  s["prior_sessions"] = prior.session_count;
  s["after_steps"] = after.total_steps;
  s["after_sessions"] = after.session_count;
  s["compute_p50_us"] = f.compute.p50_us;
  s["compute_p99_us"] = f.compute.p99_us;
  s["compute_max_us"] = f.compute.max_us;
  s["io_p50_us"] = f.io.p50_us;
  s["io_p99_us"] = f.io.p99_us;
  s["jitter_p50_us"] = f.start_jitter.p50_us;
  s["jitter_p99_us"] = f.start_jitter.p99_us;
  s["late_steps"] = f.late_steps;
  backend.describe(s);
  return s;
}

RobotSessionResult run_robot_session(RobotBackend& backend, const RobotSessionOptions& options,
                                     StopFlag& stop) {
  RobotSessionOptions o = options;
  // One link for the whole session: the body's check, then the stream on it.
  auto registry = client::Registry::connect(o.connect);
  o.brain_spec.body = brain_body(registry, o.brain, o.brain_spec.body);
  client::SessionOptions so;
  so.connect = o.connect;
  so.brain = o.brain;
  so.kind = std::string(backend.kind());
  so.spool_dir = o.spool_dir;
  so.push_branch = o.push_branch;
  so.fresh = o.fresh;
  proto::BrainState start_state;
  auto stream = client::SessionStream::start(so, &start_state, o.start_spec, std::move(registry));

  RobotSessionResult result;
  result.session_id = stream->id();
  result.start_version = stream->start_version();
  if (!o.fresh && result.start_version.empty()) {
    stream->abandon("the brain has no version to start from", o.finish_deadline);
    throw Error(ErrorKind::kNotFound, "brain '" + o.brain +
                                          "' has no version yet: start it with --fresh (its "
                                          "first push becomes the head)");
  }
  Brain brain = client::make_session_brain(o.brain_spec, o.fresh ? nullptr : &start_state);
  if (o.brain_spec.preset.empty()) o.brain_spec.preset = brain.config().preset;
  o.brain_spec.cpg = brain.config().cpg;
  result.prior = brain.counters();
  say(o.log,
      fmt::format(
          "session {} of brain '{}': {} brain, {} steps before, {} sessions", stream->id(), o.brain,
          o.fresh ? std::string("a fresh") : "version " + result.start_version.substr(0, 12),
          result.prior.total_steps, result.prior.session_count));

  BetweenSteps between;
  between.stream = stream.get();
  between.brain = &brain;
  between.stop = &stop;
  between.every = o.autosave_every;
  between.log = &o.log;
  between.steps = o.loop.steps;
  between.progress_every = std::max(1L, o.loop.steps / 10);
  LoopHooks hooks;
  hooks.on_frame = [&stream](const proto::Frame& frame) { stream->add(frame); };
  hooks.spikes_wanted = [&stream] { return stream->watched(); };
  hooks.between_steps = std::ref(between);
  brain.begin_session();
  try {
    result.figures = run_control_loop(brain, backend, o.loop, hooks, stop);
  } catch (const std::exception& e) {
    // The body failed (an I2C error, a full disk under the simulator): stand, and keep
    // what the brain learnt as the end of an aborted session, the error its reason.
    try {
      backend.stand();
    } catch (const std::exception&) {
    }
    brain.end_session();
    nlohmann::ordered_json summary = session_summary(SessionFigures{}, o, result.start_version,
                                                     result.prior, brain.counters(), backend);
    summary["reason"] = std::string("the loop failed: ") + e.what();
    try {
      stream->finish(save_brain_state(brain), summary.dump(), std::chrono::seconds(10), true);
    } catch (const std::exception&) {
    }
    throw;
  }
  if (result.figures.steps == 0) {
    // Stopped before its first step: nothing learnt, nothing to count or push.
    stream->abandon("stopped before its first step", o.finish_deadline);
    result.summary = nlohmann::ordered_json{{"end", "stopped before its first step"}};
    return result;
  }
  const bool at_once = result.figures.end == LoopEnd::kStoppedAtOnce;
  if (!at_once) backend.stand();
  brain.end_session();
  result.after = brain.counters();
  result.summary =
      session_summary(result.figures, o, result.start_version, result.prior, result.after, backend);

  // The end goes to the spool before anything is sent; at once means at once: a short wait,
  // then the spool keeps it for the next run.
  // A second stop while waiting gives up the wait too.
  const auto slice = std::chrono::milliseconds(200);
  const auto give_up =
      Clock::now() + (at_once ? std::chrono::milliseconds(1500) : o.finish_deadline);
  try {
    std::optional<client::SessionEnd> waited;
    try {
      waited = stream->finish(save_brain_state(brain), result.summary.dump(), slice);
    } catch (const Error& e) {
      if (e.kind() != ErrorKind::kUnavailable) throw;
      while (!waited) {
        try {
          waited = stream->finish_spooled(slice);
        } catch (const Error& again) {
          if (again.kind() != ErrorKind::kUnavailable || stop.load() >= 2 ||
              Clock::now() >= give_up)
            throw;
        }
      }
    }
    const client::SessionEnd& end = *waited;
    result.end_version = end.version;
    result.ref = end.ref;
    result.frames_stored = end.frames_stored;
    result.kept_as_branch = o.push_branch.empty() && !end.ref.empty() && end.ref != "head";
    if (o.autosave_every.count() > 0) {
      const auto stats = stream->stats();
      say(o.log, fmt::format("{} autosave(s) landed{}", stats.autosaves,
                             stats.last_error.empty() ? std::string()
                                                      : "; last problem: " + stats.last_error));
    }
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kUnavailable) throw;
    result.spooled = true;
    const auto stats = stream->stats();
    say(o.log, fmt::format("session {}'s end was not on the server in time ({}; {} of {} frame "
                           "batches acknowledged): frames and brain wait in {}; the next "
                           "flocke-robot run sends them",
                           stream->id(), stats.link_up ? "the link was up" : "no link",
                           stats.batches_acked, stats.batches_spooled, stream->folder().string()));
  }
  return result;
}

static int finish_recovered(client::SessionStream& stream, const RobotSessionOptions& options);

int finish_unfinished_sessions(const RobotSessionOptions& options) {
  int finished = 0;
  client::SessionOptions so;
  so.connect = options.connect;
  for (const auto& folder : client::SessionStream::unfinished(options.spool_dir)) {
    std::unique_ptr<client::SessionStream> stream;
    try {
      stream = client::SessionStream::recover(so, folder);
    } catch (const Error& e) {
      // In use by another flocke-robot, or of another server: not ours to finish.
      if (e.kind() != ErrorKind::kConflict) throw;
      say(options.log, std::string("left as it is: ") + e.what());
      continue;
    }
    try {
      finished += finish_recovered(*stream, options);
    } catch (const Error& e) {
      if (may_succeed_later(e.kind())) throw;
      // Refused for good: moved aside so it blocks no later run, and said where.
      stream.reset();
      const auto failed = options.spool_dir / "failed" / folder.filename();
      std::filesystem::create_directories(failed.parent_path());
      std::filesystem::rename(folder, failed);
      say(options.log, fmt::format("a session the server refuses ({}) moved to {}; its brain, "
                                   "if it ended, is end.brain there (flocke version push)",
                                   e.what(), failed.string()));
    }
  }
  return finished;
}

// One recovered session: its spooled end sent, or, if the robot died before it, ended
// as aborted with every frame it spooled. Returns 1.
static int finish_recovered(client::SessionStream& stream, const RobotSessionOptions& options) {
  if (!stream.has_spooled_end()) {
    const auto end = stream.abandon(
        "the robot stopped before the session's end (killed or powered off); every frame "
        "it spooled is kept, its brain after the last autosave was lost",
        options.finish_deadline);
    say(options.log, fmt::format("session {} from an earlier run ended as aborted: the robot "
                                 "stopped in it; {} frames stored, no brain pushed",
                                 stream.id(), end.frames_stored));
    return 1;
  }
  const auto end = stream.finish_spooled(options.finish_deadline);
  say(options.log, fmt::format("session {} from an earlier run finished: pushed as {} ({})",
                               stream.id(), end.version.substr(0, 12),
                               end.ref.empty() ? std::string("no ref moved") : end.ref));
  return 1;
}

// ---- offline ----

namespace {
// The offline sessions of a folder, in the order they ran (by number, not by name).
std::vector<std::filesystem::path> offline_sessions(const std::filesystem::path& dir) {
  std::vector<std::pair<long, std::filesystem::path>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "sessions", ec)) {
    const std::string name = entry.path().filename().string();
    long number = 0;
    const auto parsed = std::from_chars(name.data(), name.data() + name.size(), number);
    if (entry.is_directory() && parsed.ec == std::errc() && parsed.ptr == name.data() + name.size())
      found.emplace_back(number, entry.path());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> out;
  for (auto& [number, path] : found) out.push_back(std::move(path));
  return out;
}
}  // namespace

OfflineResult run_offline_session(RobotBackend& backend, const OfflineOptions& options,
                                  StopFlag& stop) {
  const auto& dir = options.dir;
  std::filesystem::create_directories(dir / "sessions");
  const auto brain_path = dir / "brain.pb";
  const bool fresh = options.fresh || !std::filesystem::exists(brain_path);
  std::optional<proto::BrainState> start;
  if (!fresh) start = read_brain_file(brain_path);
  Brain brain = client::make_session_brain(options.brain_spec, start ? &*start : nullptr);

  const auto earlier = offline_sessions(dir);
  long number = 1;
  if (!earlier.empty()) number = std::stol(earlier.back().filename().string()) + 1;
  OfflineResult result;
  result.session_dir = dir / "sessions" / fmt::format("{:04}", number);
  std::filesystem::create_directories(result.session_dir);
  nlohmann::ordered_json meta;
  meta["start"] = fresh ? "fresh" : "file";
  meta["fresh_seed"] = options.brain_spec.fresh_seed;
  meta["body"] = options.brain_spec.body;
  meta["preset"] = brain.config().preset;
  meta["cpg"] = std::string(cpg_kind_name(brain.config().cpg));
  meta["kind"] = std::string(backend.kind());
  env().write_file_durably(result.session_dir / "meta.json", meta.dump(2) + "\n");
  // The start itself, so sync finds the version it was by content, whatever happened since.
  if (start) write_brain_file(result.session_dir / "start.pb", *start);

  FrameFileWriter frames(result.session_dir / "frames.log");
  LoopHooks hooks;
  hooks.on_frame = [&frames](const proto::Frame& frame) { frames.add(frame); };
  result.prior = brain.counters();
  brain.begin_session();
  try {
    result.figures = run_control_loop(brain, backend, options.loop, hooks, stop);
  } catch (const std::exception&) {
    try {
      backend.stand();  // the frames so far stay; with no end.pb, sync leaves the session out
    } catch (const std::exception&) {
    }
    throw;
  }
  frames.close();
  if (result.figures.steps == 0) {
    // Stopped before its first step: no session to keep, the brain as it was.
    std::filesystem::remove_all(result.session_dir);
    result.session_dir.clear();
    say(options.log, "stopped before the first step: no offline session kept");
    return result;
  }
  if (result.figures.end != LoopEnd::kStoppedAtOnce) backend.stand();
  brain.end_session();
  result.after = brain.counters();
  env().sync_file(result.session_dir / "frames.log");

  RobotSessionOptions described;
  described.fresh = fresh;
  described.brain_spec = options.brain_spec;
  described.brain_spec.preset = brain.config().preset;
  described.brain_spec.cpg = brain.config().cpg;
  described.loop = options.loop;
  result.summary =
      session_summary(result.figures, described, "file", result.prior, result.after, backend);
  const auto& summary = result.summary;
  const proto::BrainState end = save_brain_state(brain);
  // end.pb last of the session's files: a session with it is whole.
  env().write_file_durably(result.session_dir / "summary.json", summary.dump() + "\n");
  write_brain_file(result.session_dir / "end.pb", end);
  write_brain_file(brain_path, end);  // the next offline session starts from here
  say(options.log,
      fmt::format("offline session {} ended: {} steps; upload it with "
                  "flocke-robot --brain NAME sync {}",
                  result.session_dir.filename().string(), result.figures.steps, dir.string()));
  return result;
}

std::string pull_for_offline(const client::ConnectOptions& connect, const std::string& brain,
                             const std::string& spec, const std::filesystem::path& dir) {
  auto registry = client::Registry::connect(connect);
  if (!offline_sessions(dir).empty()) {
    throw Error(ErrorKind::kConflict, dir.string() +
                                          " holds offline sessions: sync them first (flocke-robot "
                                          "sync), or pull into another folder");
  }
  const proto::Pulled pulled = registry.pull(brain, spec);
  const std::string body = registry.brain(brain).body();
  std::filesystem::create_directories(dir);
  write_brain_file(dir / "origin.pb", pulled.state());
  write_brain_file(dir / "brain.pb", pulled.state());
  env().write_file_durably(dir / "origin",
                           brain + "\n" + pulled.version().id() + "\n" + body + "\n");
  return pulled.version().id();
}

namespace {

bool same_state(const proto::BrainState& a, const std::filesystem::path& file) {
  return std::filesystem::exists(file) &&
         read_brain_file(file).SerializeAsString() == a.SerializeAsString();
}

// The server version an offline session started from: the brain it began with, found among
// the ends of the sessions before it that were uploaded, or the version pulled; "" if none.
std::string start_version_of(const std::filesystem::path& dir,
                             const std::vector<std::filesystem::path>& sessions, std::size_t index,
                             const std::string& origin_version) {
  const proto::BrainState start = read_brain_file(sessions[index] / "start.pb");
  for (std::size_t i = index; i-- > 0;) {
    if (std::filesystem::exists(sessions[i] / "synced") &&
        same_state(start, sessions[i] / "end.pb"))
      return first_line(env().read_file(sessions[i] / "synced"));
  }
  if (!origin_version.empty() && same_state(start, dir / "origin.pb")) return origin_version;
  return "";
}

// Only one sync of a folder at a time: its lock, or Error(kConflict).
std::unique_ptr<client::FileLock> lock_folder_for_sync(const std::filesystem::path& dir) {
  auto lock = env().try_lock(dir / "sync.lock");
  if (!lock)
    throw Error(ErrorKind::kConflict,
                "another flocke-robot sync of " + dir.string() + " is running");
  return lock;
}

}  // namespace

SyncReport sync_offline(const client::ConnectOptions& connect, const std::string& brain,
                        const std::filesystem::path& dir,
                        const std::function<void(const std::string&)>& log) {
  SyncReport report;
  if (!std::filesystem::is_directory(dir / "sessions"))
    throw Error(ErrorKind::kNotFound, dir.string() + " holds no offline sessions");
  const auto lock = lock_folder_for_sync(dir);
  const auto sessions = offline_sessions(dir);

  std::string origin_version;
  if (std::filesystem::exists(dir / "origin")) {
    std::istringstream origin(env().read_file(dir / "origin"));
    std::string origin_brain;
    std::getline(origin, origin_brain);
    std::getline(origin, origin_version);
    if (origin_brain != brain) {
      throw Error(ErrorKind::kInvalidArgument, dir.string() + " was pulled from brain '" +
                                                   origin_brain + "', not '" + brain + "'");
    }
  }
  auto registry = client::Registry::connect(connect);
  for (std::size_t i = 0; i < sessions.size(); ++i) {
    const auto& folder = sessions[i];
    if (std::filesystem::exists(folder / "synced")) {
      ++report.already;
      continue;
    }
    if (!std::filesystem::exists(folder / "end.pb")) {
      say(log, folder.string() + " did not end (the robot stopped in it): not uploaded");
      continue;
    }
    // A sync killed mid-upload: if the server has the whole session, it is recorded as
    // uploaded; else that partial session ends as aborted and the upload starts again.
    if (std::filesystem::exists(folder / "uploading")) {
      const std::string text = first_line(env().read_file(folder / "uploading"));
      std::int64_t earlier = 0;
      if (std::from_chars(text.data(), text.data() + text.size(), earlier).ec == std::errc() &&
          earlier > 0) {
        try {
          const proto::Session s = registry.session(earlier);
          if (s.status() == "ended" && !s.end_version().empty()) {
            env().write_file_durably(folder / "synced", s.end_version() + "\n");
            std::filesystem::remove(folder / "uploading");
            ++report.already;
            continue;
          }
          if (s.status() == "live" || s.status() == "interrupted")
            end_session_aborted(registry, earlier, "an interrupted upload, done again");
        } catch (const Error&) {
        }
      }
    }
    const auto meta = nlohmann::json::parse(env().read_file(folder / "meta.json"));
    const bool fresh = meta.value("start", "") == "fresh";
    const std::string start =
        fresh ? std::string() : start_version_of(dir, sessions, i, origin_version);
    if (!fresh && start.empty()) {
      throw Error(ErrorKind::kInvalidArgument,
                  folder.string() +
                      " started from a brain no uploaded version is (pull the brain into the "
                      "folder with flocke-robot pull before running offline)");
    }
    client::SessionOptions so;
    so.connect = connect;
    so.brain = brain;
    so.kind = meta.value("kind", "sim");
    so.spool_dir = dir / "spool";
    so.fresh = fresh;
    auto stream = client::SessionStream::start(so, nullptr, start, registry);  // the sync's link
    env().write_file_durably(folder / "uploading", std::to_string(stream->id()) + "\n");
    for (const auto& batch : read_frame_file(folder / "frames.log"))
      for (const auto& frame : batch.frames()) stream->add(frame);
    auto summary = nlohmann::ordered_json::parse(env().read_file(folder / "summary.json"));
    summary["start"] = fresh ? std::string("fresh") : start;
    summary["offline"] = folder.filename().string();
    const auto end = stream->finish(read_brain_file(folder / "end.pb"), summary.dump(),
                                    std::chrono::minutes(30));
    env().write_file_durably(folder / "synced", end.version + "\n");
    std::filesystem::remove(folder / "uploading");
    ++report.uploaded;
    report.session_ids.push_back(stream->id());
    report.refs.push_back(end.ref);
    say(log, fmt::format("{} uploaded as session {} ({} frames), brain pushed as {} ({})",
                         folder.filename().string(), stream->id(), end.frames_stored,
                         end.version.substr(0, 12), end.ref.empty() ? "no ref moved" : end.ref));
  }
  return report;
}

}  // namespace flocke::robot
