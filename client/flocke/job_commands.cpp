// flocke job ...: submit a training run in MuJoCo on the server, list, show, watch its
// progress (a bar for people, one JSON line per event with --json), cancel.
#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <future>

#include "client/flocke/cli_context.h"

namespace flocke::cli {
namespace {

void print_job(const CliContext& ctx, const proto::Job& j) {
  if (ctx.print_json(j)) return;
  fmt::print("job {} on brain {}: {} ({:.0f} %)\n", j.id(), j.brain(), j.status(),
             100 * j.progress());
  fmt::print("  spec {}\n  base {}\n", j.spec_json(),
             j.base_version().empty() ? "fresh" : short_id(j.base_version()));
  if (!j.result_version().empty())
    fmt::print("  result version {}\n", short_id(j.result_version()));
  if (j.session_id()) fmt::print("  sim session {}\n", j.session_id());
  if (!j.error().empty()) fmt::print("  error: {}\n", j.error());
}

// Follows a job until it ends; returns its final record. Exit status 1 unless it succeeded.
proto::Job watch(CliContext& ctx, std::int64_t id) {
  // Shared with the handler, which the connection may call until it is closed.
  struct Watch {
    std::promise<void> ended;
    bool finished = false;
  };
  auto w = std::make_shared<Watch>();
  auto done = w->ended.get_future();
  const bool bar = !ctx.json && ::isatty(STDERR_FILENO);
  const bool json = ctx.json;
  ctx.registry().watch_job(id, [w, bar, json](const proto::Event& e) {
    if (w->finished) return;
    if (e.has_job_progress()) {
      const auto& p = e.job_progress();
      if (json) {
        fmt::print("{}\n", json_of(p));
        std::fflush(stdout);
      } else if (bar) {
        const int width = 30;
        const int filled = static_cast<int>(width * std::clamp(p.progress(), 0.0, 1.0));
        fmt::print(stderr,
                   "\r[{:<{}}] {:>3.0f}%  step {}/{}  distance {:.2f} m  falls {}  competence "
                   "{:.2f}  CPG {:.0f}%",
                   std::string(static_cast<std::size_t>(filled), '#'), width, 100 * p.progress(),
                   p.step(), p.steps(), p.distance_m(), p.falls(), p.competence(),
                   100 * p.cpg_weight());
        std::fflush(stderr);
      }
    } else if (e.has_watch_ended()) {
      w->finished = true;
      w->ended.set_value();
    }
  });
  done.get();
  if (bar) fmt::print(stderr, "\n");
  return ctx.registry().job(id);
}

int exit_status(const proto::Job& j) { return j.status() == "succeeded" ? 0 : 1; }

}  // namespace

void add_job_commands(CLI::App& app, CliContext& ctx) {
  auto* job =
      app.add_subcommand("job", "training jobs on the server: submit, list, show, watch, cancel");
  job->require_subcommand(1);
  {
    auto* c = job->add_subcommand("submit", "train a brain in MuJoCo on the server");
    auto brain = std::make_shared<std::string>();
    auto scene = std::make_shared<std::string>("flat");
    auto course = std::make_shared<std::string>("seeded");
    auto steps = std::make_shared<long>(10000);
    auto seed = std::make_shared<std::uint64_t>(1);
    auto base = std::make_shared<std::string>();
    auto fresh = std::make_shared<bool>(false);
    auto without = std::make_shared<std::vector<std::string>>();
    auto follow = std::make_shared<bool>(false);
    c->add_option("brain", *brain)->required();
    c->add_option("--scene", *scene, "flat, wall, light, ball, hills")->capture_default_str();
    c->add_option("--course", *course,
                  "light and wall scenes: seeded (lamps off the path, angled wall trials) or "
                  "reference (lamps ahead, head-on trials)")
        ->capture_default_str();
    c->add_option("--steps", *steps, "control steps of 5 ms")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);
    c->add_option("--seed", *seed)->capture_default_str();
    c->add_option("--base", *base, "version to start from (default: head)");
    c->add_flag("--fresh", *fresh, "start from a fresh brain, not head")->excludes("--base");
    c->add_option("--without", *without, "switch a mechanism off (a control arm); repeatable");
    c->add_flag("--watch", *follow, "follow its progress until it ends");
    c->callback([&ctx, brain, scene, course, steps, seed, base, fresh, without, follow] {
      client::JobSpec job(*brain, *steps);
      job.scene = *scene;
      job.course = *course;
      job.seed = *seed;
      job.base = *base;
      job.fresh = *fresh;
      job.without = *without;
      const auto submitted = ctx.registry().submit_job(job);
      if (!*follow) {
        print_job(ctx, submitted);
        return;
      }
      if (!ctx.json) fmt::print(stderr, "job {} submitted\n", submitted.id());
      const proto::Job final_state = watch(ctx, submitted.id());
      print_job(ctx, final_state);
      if (exit_status(final_state) != 0) throw CLI::RuntimeError(1);
    });
  }
  {
    auto* c = job->add_subcommand("list", "jobs, newest first");
    c->callback([&ctx] {
      const proto::JobList list = ctx.registry().jobs();
      if (ctx.print_json(list)) return;
      std::vector<std::vector<std::string>> rows;
      for (const auto& j : list.jobs()) {
        rows.push_back({std::to_string(j.id()), j.brain(), j.status(),
                        fmt::format("{:.0f}%", 100 * j.progress()), short_id(j.result_version()),
                        local_time(j.created_unix_ms()), j.spec_json()});
      }
      print_table({"JOB", "BRAIN", "STATUS", "PROGRESS", "RESULT", "CREATED", "SPEC"}, rows);
    });
  }
  {
    auto* c = job->add_subcommand("show", "one job");
    auto id = std::make_shared<std::int64_t>(0);
    c->add_option("id", *id)->required();
    c->callback([&ctx, id] { print_job(ctx, ctx.registry().job(*id)); });
  }
  {
    auto* c = job->add_subcommand("watch", "follow a job's progress until it ends");
    auto id = std::make_shared<std::int64_t>(0);
    c->add_option("id", *id)->required();
    c->callback([&ctx, id] {
      const proto::Job final_state = watch(ctx, *id);
      print_job(ctx, final_state);
      if (exit_status(final_state) != 0) throw CLI::RuntimeError(1);
    });
  }
  {
    auto* c = job->add_subcommand("cancel", "stop a queued or running job (it leaves no version)");
    auto id = std::make_shared<std::int64_t>(0);
    c->add_option("id", *id)->required();
    c->callback([&ctx, id] { print_job(ctx, ctx.registry().cancel_job(*id)); });
  }
}

}  // namespace flocke::cli
