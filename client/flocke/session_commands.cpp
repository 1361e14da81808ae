// flocke session ...: list, show, export (CSV), watch a live one, stop one remotely,
// upload a telemetry file (flocke-train --telemetry) as a session, and replay one bit for bit.
#include <fmt/core.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

#include "client/flocke/cli_context.h"
#include "client/lib/frame_file.h"
#include "client/lib/session_brain.h"
#include "client/lib/session_replay.h"
#include "client/lib/session_stream.h"
#include "proto/wire_defaults.h"

namespace flocke::cli {
namespace {

std::vector<std::string> session_row(const proto::Session& s) {
  return {std::to_string(s.id()),
          s.brain(),
          s.robot(),
          s.kind(),
          s.status(),
          std::to_string(s.frame_count()),
          short_id(s.start_version()),
          short_id(s.end_version()),
          local_time(s.started_unix_ms())};
}
const std::vector<std::string> kSessionHeader = {"SESSION", "BRAIN", "ROBOT", "KIND",   "STATUS",
                                                 "FRAMES",  "START", "END",   "STARTED"};

void print_session(const CliContext& ctx, const proto::Session& s) {
  if (ctx.print_json(s)) return;
  print_table(kSessionHeader, {session_row(s)});
  if (s.summary_json() != "{}" && !s.summary_json().empty())
    fmt::print("summary {}\n", s.summary_json());
}

// ReadFrames pages as large as the server sends, for the fewest round trips.
constexpr std::uint32_t kReplayPageFrames = wire::kMaxReadFrames;
// Progress on a terminal only from this many frames: shorter replays take a few seconds.
constexpr std::int64_t kReplayProgressFrames = 100000;

// Replays session `id` and prints what it found; true when every step and the end match.
bool replay_session(CliContext& ctx, std::int64_t id) {
  const proto::Session session = ctx.registry().session(id);
  const client::SessionStart start =
      client::session_start(session, ctx.registry().brain(session.brain()));

  std::optional<proto::BrainState> start_state;
  if (!start.start_version.empty())
    start_state = ctx.registry().pull(session.brain(), start.start_version).state();
  Brain brain = client::make_session_brain(start.spec, start_state ? &*start_state : nullptr);
  start_state.reset();  // the brain holds it now; a large state need not stay twice

  const bool progress = isatty(STDERR_FILENO) && session.frame_count() >= kReplayProgressFrames;
  client::SessionReplayer replayer(brain);
  const auto show_progress = [&] {
    fmt::print(stderr, "\rreplayed {} of {} steps", replayer.report().steps, session.frame_count());
  };
  try {
    ctx.registry().every_frame(
        id,
        [&](const proto::Frame& frame) {
          replayer.step(frame);
          if (progress && replayer.report().steps % kReplayPageFrames == 0) show_progress();
        },
        kReplayPageFrames);
  } catch (const Error& e) {
    if (progress) fmt::print(stderr, "\n");
    if (e.kind() != ErrorKind::kInvalidArgument) throw;
    // A frame without the replay fields, or a gap: the session's record, not the request.
    throw Error(ErrorKind::kInvalidArgument, "session " + std::to_string(id) + ": " + e.what());
  }
  if (progress) {
    show_progress();
    fmt::print(stderr, "\n");
  }

  std::optional<proto::BrainState> end_state;
  if (!session.end_version().empty())
    end_state = ctx.registry().pull(session.brain(), session.end_version()).state();
  const client::ReplayReport report = replayer.finish(end_state ? &*end_state : nullptr);
  const auto& diff = report.first_difference;
  const bool matches = !diff && report.end_state_matches.value_or(true);

  if (ctx.json) {
    nlohmann::ordered_json out;
    out["session"] = id;
    out["steps"] = report.steps;
    out["first_differing_step"] = diff ? nlohmann::json(diff->step) : nlohmann::json();
    out["joint"] = diff ? nlohmann::json(diff->joint) : nlohmann::json();
    // As the float's shortest text, not its double's digits; NaN becomes null.
    const auto number = [](float f) {
      return nlohmann::json(std::strtod(fmt::format("{}", f).c_str(), nullptr));
    };
    out["recorded"] = diff ? number(diff->recorded) : nlohmann::json();
    out["replayed"] = diff ? number(diff->replayed) : nlohmann::json();
    out["end_version"] = session.end_version();
    out["end_state_matches"] =
        report.end_state_matches ? nlohmann::json(*report.end_state_matches) : nlohmann::json();
    out["end_state_difference"] = report.end_state_difference;
    fmt::print("{}\n", out.dump());
    return matches;
  }
  std::string steps = diff ? fmt::format("step {} differs (joint {}: recorded {}, replayed {})",
                                         diff->step, diff->joint, diff->recorded, diff->replayed)
                           : fmt::format("all {} steps match", report.steps);
  std::string end;
  if (!report.end_state_matches)
    end = "no end version to compare";
  else if (*report.end_state_matches)
    end = "the end state equals version " + short_id(session.end_version());
  else
    end = fmt::format("the end state differs from version {}: {} (replayed vs pushed)",
                      short_id(session.end_version()), report.end_state_difference);
  fmt::print("session {}: {}; {}\n", id, steps, end);
  return matches;
}

}  // namespace

void add_session_commands(CLI::App& app, CliContext& ctx) {
  auto* session =
      app.add_subcommand("session", "sessions: list, show, export, watch, stop, upload, replay");
  session->require_subcommand(1);
  {
    auto* c = session->add_subcommand("list", "sessions, newest first");
    auto brain = std::make_shared<std::string>();
    auto robot = std::make_shared<std::string>();
    auto live = std::make_shared<bool>(false);
    auto limit = std::make_shared<unsigned>(100);
    c->add_option("--brain", *brain);
    c->add_option("--robot", *robot);
    c->add_flag("--live", *live, "live (and interrupted) sessions only");
    c->add_option("--limit", *limit)->capture_default_str();
    c->callback([&ctx, brain, robot, live, limit] {
      client::SessionQuery query;
      query.brain = *brain;
      query.robot = *robot;
      query.live_only = *live;
      query.limit = *limit;
      const proto::SessionList list = ctx.registry().sessions(query);
      if (ctx.print_json(list)) return;
      std::vector<std::vector<std::string>> rows;
      for (const auto& s : list.sessions()) rows.push_back(session_row(s));
      print_table(kSessionHeader, rows);
    });
  }
  {
    auto* c = session->add_subcommand("show", "one session");
    auto id = std::make_shared<std::int64_t>(0);
    c->add_option("id", *id)->required();
    c->callback([&ctx, id] { print_session(ctx, ctx.registry().session(*id)); });
  }
  {
    auto* c = session->add_subcommand("export", "a session's frames as CSV (one line per frame)");
    auto id = std::make_shared<std::int64_t>(0);
    auto file = std::make_shared<std::string>();
    c->add_option("id", *id)->required();
    c->add_option("-o,--output", *file, "CSV file (default: standard output)");
    c->callback([&ctx, id, file] {
      const std::string csv = ctx.registry().export_csv(*id);
      if (file->empty()) {
        std::fwrite(csv.data(), 1, csv.size(), stdout);
        return;
      }
      std::ofstream out(*file, std::ios::binary);
      out << csv;
      if (!out.flush()) throw Error(ErrorKind::kIo, "cannot write " + *file);
      fmt::print(stderr, "wrote {} bytes to {}\n", csv.size(), *file);
    });
  }
  {
    auto* c = session->add_subcommand(
        "stop", "ask a live robot session to end (the robot pushes its brain)");
    auto id = std::make_shared<std::int64_t>(0);
    auto reason = std::make_shared<std::string>();
    c->add_option("id", *id)->required();
    c->add_option("--reason", *reason);
    c->callback([&ctx, id, reason] {
      const proto::Session stopped = ctx.registry().stop_session(*id, *reason);
      if (!ctx.print_json(stopped))
        fmt::print("asked session {} ({}) to stop\n", *id, stopped.robot());
    });
  }
  {
    auto* c = session->add_subcommand("watch", "a live session's frames as they are stored");
    auto id = std::make_shared<std::int64_t>(0);
    auto count = std::make_shared<long>(0);
    c->add_option("id", *id)->required();
    c->add_option("--frames", *count, "stop after this many frames (0 = until the session ends)");
    c->callback([&ctx, id, count] {
      // Shared with the handler, which the connection may call until it is closed.
      struct Watch {
        std::promise<std::string> ended;
        long seen = 0;
        bool finished = false;
      };
      auto w = std::make_shared<Watch>();
      auto done = w->ended.get_future();
      const bool json = ctx.json;
      const long limit = *count;
      // Throws unless the session exists and is live.
      ctx.registry().watch_session(*id, [w, json, limit](const proto::Event& e) {
        if (w->finished) return;
        if (e.has_frames()) {
          for (const auto& f : e.frames().frames()) {
            if (json) {
              fmt::print("{}\n", json_of(f));
            } else {
              fmt::print(
                  "{:>8} {:8.2f} s  roll {:+.3f} pitch {:+.3f}  competence {:.3f}  DA {:.3f}\n",
                  f.sequence(), f.time_s(), f.roll_rad(), f.pitch_rad(), f.competence(),
                  f.dopamine());
            }
            if (limit > 0 && ++w->seen >= limit) {
              w->finished = true;
              w->ended.set_value("enough frames");
              break;
            }
          }
          std::fflush(stdout);
        } else if (e.has_skipped_frames()) {
          fmt::print(stderr, "(skipped {} frames: this terminal is slower than the robot)\n",
                     e.skipped_frames());
        } else if (e.has_watch_ended()) {
          w->finished = true;
          w->ended.set_value(e.watch_ended().reason());
        }
      });
      fmt::print(stderr, "watch ended: {}\n", done.get());
    });
  }
  {
    auto* c = session->add_subcommand("upload", "store a telemetry file as a session of a brain");
    auto brain = std::make_shared<std::string>();
    auto file = std::make_shared<std::string>();
    auto kind = std::make_shared<std::string>("sim");
    c->add_option("brain", *brain)->required();
    c->add_option("file", *file, "FrameBatch records (flocke-train --telemetry)")
        ->required()
        ->check(CLI::ExistingFile);
    c->add_option("--kind", *kind, "sim or hardware")->capture_default_str();
    c->callback([&ctx, brain, file, kind] {
      const auto batches = read_frame_file(*file);
      // Streamed as a robot streams (SessionStream's window and retries), its spool a
      // folder of its own that goes with the session's end.
      const auto spool =
          std::filesystem::temp_directory_path() / fmt::format("flocke-upload-{}", ::getpid());
      client::SessionOptions o;
      o.connect = ctx.connect_options();
      o.brain = *brain;
      o.kind = *kind;
      o.spool_dir = spool;
      auto stream = client::SessionStream::start(o, nullptr, "", ctx.registry());  // its link
      for (const auto& b : batches)
        for (const auto& f : b.frames()) stream->add(f);
      stream->end_without_brain("{}", false, std::chrono::minutes(5));
      const std::int64_t id = stream->id();
      stream.reset();
      std::error_code ec;
      std::filesystem::remove_all(spool, ec);
      print_session(ctx, ctx.registry().session(id));
    });
  }
  {
    auto* c = session->add_subcommand(
        "replay",
        "re-run a session's brain on its recorded sensors: every command and the end state "
        "must match bit for bit (exit 1 if not)");
    auto id = std::make_shared<std::int64_t>(0);
    c->add_option("id", *id)->required();
    c->callback([&ctx, id] {
      if (!replay_session(ctx, *id)) throw CLI::RuntimeError(1);
    });
  }
}

}  // namespace flocke::cli
