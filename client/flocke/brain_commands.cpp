// flocke brain ...: create, list, show, log, diff, tag, rollback, undo, reflog, delete,
// import and export; flocke version ...: pull, push, show.
#include <fmt/core.h>

#include "client/flocke/cli_context.h"
#include "client/lib/brain_file.h"

namespace flocke::cli {
namespace {

void print_brain(const proto::Brain& b) {
  fmt::print("brain {} ({} body, {} topology {})\n", b.name(), b.body(), b.preset(),
             b.fingerprint());
  fmt::print("  created {}\n", local_time(b.created_unix_ms()));
  if (!b.head().id().empty()) {
    fmt::print("  head {}: {} steps over {} sessions, by {} {}, \"{}\"\n", short_id(b.head().id()),
               b.head().total_steps(), b.head().session_count(), b.head().author_kind(),
               b.head().author(), b.head().message());
  }
  std::vector<std::vector<std::string>> rows;
  for (const auto& [ref, version] : b.refs()) rows.push_back({ref, version});
  std::sort(rows.begin(), rows.end());
  for (const auto& r : rows) fmt::print("  ref {} -> {}\n", r[0], short_id(r[1]));
}

void print_versions(const proto::VersionList& list) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& v : list.versions()) {
    rows.push_back({short_id(v.id()), v.parents().empty() ? "-" : short_id(v.parents(0)),
                    v.author_kind() + ":" + v.author(), std::to_string(v.total_steps()),
                    std::to_string(v.session_count()),
                    v.session_id() ? std::to_string(v.session_id()) : "-",
                    local_time(v.created_unix_ms()), v.message()});
  }
  print_table({"VERSION", "PARENT", "AUTHOR", "STEPS", "SESSIONS", "SESSION", "CREATED", "MESSAGE"},
              rows);
}

// Where a ref points after a tag, rollback or undo.
void print_ref(const CliContext& ctx, const proto::RefPosition& ref) {
  if (!ctx.print_json(ref)) fmt::print("{} -> {}\n", ref.ref(), short_id(ref.version()));
}

void print_change(const proto::WeightChange& c) {
  fmt::print("  {:<28} {:>7} of {:>7} changed  mean |dw| {:.5f}  max {:.5f}\n", c.name(),
             c.changed(), c.weights(), c.mean_abs_delta(), c.max_abs_delta());
}

}  // namespace

void add_brain_commands(CLI::App& app, CliContext& ctx) {
  auto* brain = app.add_subcommand("brain", "brains: create, list, show, log, diff, refs, files");
  brain->require_subcommand(1);

  {
    auto* c = brain->add_subcommand("create", "a new brain, with a fresh version at head");
    auto name = std::make_shared<std::string>();
    auto body = std::make_shared<std::string>("freenove");
    auto preset = std::make_shared<std::string>();
    auto cpg = std::make_shared<std::string>("sine");
    auto seed = std::make_shared<std::uint64_t>(1);
    c->add_option("name", *name, "brain name (a-z 0-9 . _ -)")->required();
    c->add_option("--body", *body, "freenove or go2")->capture_default_str();
    c->add_option("--preset", *preset, "topology (default: the body's)");
    c->add_option("--cpg", *cpg, "sine, freenove, mogli")->capture_default_str();
    c->add_option("--seed", *seed, "seed of the fresh brain")->capture_default_str();
    c->callback([&ctx, name, body, preset, cpg, seed] {
      client::NewBrain made(*name, *body);
      made.preset = *preset;
      made.cpg = *cpg;
      made.seed = *seed;
      const proto::Brain b = ctx.registry().create_brain(made);
      if (!ctx.print_json(b)) print_brain(b);
    });
  }
  {
    auto* c = brain->add_subcommand("list", "every brain you can reach");
    c->callback([&ctx] {
      const proto::BrainList list = ctx.registry().brains();
      if (ctx.print_json(list)) return;
      std::vector<std::vector<std::string>> rows;
      for (const auto& b : list.brains()) {
        rows.push_back({b.name(), b.body(), b.preset(), short_id(b.head().id()),
                        std::to_string(b.head().total_steps()),
                        std::to_string(b.head().session_count())});
      }
      print_table({"BRAIN", "BODY", "TOPOLOGY", "HEAD", "STEPS", "SESSIONS"}, rows);
    });
  }
  {
    auto* c = brain->add_subcommand("show", "a brain, its head and refs");
    auto name = std::make_shared<std::string>();
    c->add_option("name", *name)->required();
    c->callback([&ctx, name] {
      const proto::Brain b = ctx.registry().brain(*name);
      if (!ctx.print_json(b)) print_brain(b);
    });
  }
  {
    auto* c = brain->add_subcommand("log", "a brain's versions, newest first");
    auto name = std::make_shared<std::string>();
    auto limit = std::make_shared<unsigned>(0);
    c->add_option("name", *name)->required();
    c->add_option("--limit", *limit, "at most this many (0 = all)");
    c->callback([&ctx, name, limit] {
      const proto::VersionList versions = ctx.registry().log(*name, *limit);
      if (!ctx.print_json(versions)) print_versions(versions);
    });
  }
  {
    auto* c =
        brain->add_subcommand("diff", "what learning changed between two versions, by population");
    auto name = std::make_shared<std::string>();
    auto from = std::make_shared<std::string>("head~1");
    auto to = std::make_shared<std::string>("head");
    c->add_option("name", *name)->required();
    c->add_option("from", *from, "version (id, prefix, ref, ref~N)")->capture_default_str();
    c->add_option("to", *to, "version")->capture_default_str();
    c->callback([&ctx, name, from, to] {
      const proto::Diff d = ctx.registry().diff(*name, *from, *to);
      if (ctx.print_json(d)) return;
      fmt::print("{} -> {}\n", short_id(d.from()), short_id(d.to()));
      fmt::print("by synapse group:\n");
      for (const auto& g : d.synapse_groups()) print_change(g);
      fmt::print("by target population:\n");
      for (const auto& p : d.populations()) print_change(p);
      fmt::print("cerebellum:\n");
      print_change(d.parallel_fibres());
      fmt::print("motor readout:\n");
      for (const auto& r : d.readouts()) print_change(r);
      fmt::print("counters and gate:\n");
      for (const auto& s : d.scalars())
        fmt::print("  {:<28} {} -> {}\n", s.name(), s.from(), s.to());
    });
  }
  {
    auto* c = brain->add_subcommand("tag", "point a ref (not head) at a version");
    auto name = std::make_shared<std::string>();
    auto tag = std::make_shared<std::string>();
    auto target = std::make_shared<std::string>("head");
    c->add_option("name", *name)->required();
    c->add_option("tag", *tag, "ref name, such as stable")->required();
    c->add_option("version", *target)->capture_default_str();
    c->callback(
        [&ctx, name, tag, target] { print_ref(ctx, ctx.registry().tag(*name, *tag, *target)); });
  }
  {
    auto* c = brain->add_subcommand("rollback", "move a ref back to an earlier version (undoable)");
    auto name = std::make_shared<std::string>();
    auto target = std::make_shared<std::string>();
    auto ref = std::make_shared<std::string>("head");
    auto why = std::make_shared<std::string>();
    c->add_option("name", *name)->required();
    c->add_option("version", *target,
                  "where to: id, prefix, ref, head~N (default: the ref's parent, REF~1)");
    c->add_option("--ref", *ref)->capture_default_str();
    c->add_option("--why", *why, "recorded in the ref log");
    c->callback([&ctx, name, target, ref, why] {
      print_ref(
          ctx, ctx.registry().rollback(*name, target->empty() ? *ref + "~1" : *target, *ref, *why));
    });
  }
  {
    auto* c = brain->add_subcommand("undo", "undo a ref's last move (a rollback included)");
    auto name = std::make_shared<std::string>();
    auto ref = std::make_shared<std::string>("head");
    c->add_option("name", *name)->required();
    c->add_option("--ref", *ref)->capture_default_str();
    c->callback([&ctx, name, ref] { print_ref(ctx, ctx.registry().undo(*name, *ref)); });
  }
  {
    auto* c = brain->add_subcommand("reflog", "a ref's moves, newest first");
    auto name = std::make_shared<std::string>();
    auto ref = std::make_shared<std::string>("head");
    c->add_option("name", *name)->required();
    c->add_option("--ref", *ref)->capture_default_str();
    c->callback([&ctx, name, ref] {
      const proto::RefLog log = ctx.registry().ref_log(*name, *ref);
      if (ctx.print_json(log)) return;
      std::vector<std::vector<std::string>> rows;
      for (const auto& m : log.moves()) {
        rows.push_back({local_time(m.at_unix_ms()), short_id(m.old_version()),
                        short_id(m.new_version()), m.who(), m.why()});
      }
      print_table({"WHEN", "FROM", "TO", "WHO", "WHY"}, rows);
    });
  }
  {
    auto* c = brain->add_subcommand(
        "delete", "delete a brain (its name is freed; history stays in the store)");
    auto name = std::make_shared<std::string>();
    auto yes = std::make_shared<bool>(false);
    c->add_option("name", *name)->required();
    c->add_flag("--yes", *yes, "really delete")->required();
    c->callback([&ctx, name, yes] {
      ctx.registry().delete_brain(*name);
      if (!ctx.print_json(proto::Done())) fmt::print("deleted brain {}\n", *name);
    });
  }
  {
    auto* c = brain->add_subcommand(
        "import", "store a brain file as a new version (creating the brain if needed)");
    auto name = std::make_shared<std::string>();
    auto file = std::make_shared<std::string>();
    auto body = std::make_shared<std::string>();
    auto message = std::make_shared<std::string>();
    c->add_option("name", *name)->required();
    c->add_option("file", *file, "a brain file (flocke-train --save, brain export)")
        ->required()
        ->check(CLI::ExistingFile);
    c->add_option("--body", *body, "body of a new brain [freenove]");
    c->add_option("--message", *message);
    c->callback([&ctx, name, file, body, message] {
      const proto::Pushed pushed =
          ctx.registry().import_brain(*name, read_brain_file(*file), *body, *message);
      if (!ctx.print_json(pushed))
        fmt::print("imported {} as version {}\n", *file, short_id(pushed.version().id()));
    });
  }
  {
    auto* c = brain->add_subcommand("export", "write a version of a brain to a brain file");
    auto name = std::make_shared<std::string>();
    auto file = std::make_shared<std::string>();
    auto spec = std::make_shared<std::string>("head");
    c->add_option("name", *name)->required();
    c->add_option("file", *file)->required();
    c->add_option("--version", *spec)->capture_default_str();
    c->callback([&ctx, name, file, spec] {
      require_brain_file_folder(*file);
      const proto::Pulled pulled = ctx.registry().pull(*name, *spec);
      write_brain_file(*file, pulled.state());
      if (!ctx.print_json(pulled.version()))
        fmt::print("wrote version {} to {}\n", short_id(pulled.version().id()), *file);
    });
  }
}

void add_version_commands(CLI::App& app, CliContext& ctx) {
  auto* version = app.add_subcommand("version", "versions of a brain: show, pull, push");
  version->require_subcommand(1);
  {
    auto* c = version->add_subcommand("show", "one version");
    auto name = std::make_shared<std::string>();
    auto spec = std::make_shared<std::string>("head");
    c->add_option("brain", *name)->required();
    c->add_option("version", *spec)->capture_default_str();
    c->callback([&ctx, name, spec] {
      const proto::Pulled pulled = ctx.registry().pull(*name, *spec);
      if (ctx.print_json(pulled.version())) return;
      proto::VersionList list;
      *list.add_versions() = pulled.version();
      print_versions(list);
    });
  }
  {
    auto* c = version->add_subcommand("pull", "a version's state into a brain file");
    auto name = std::make_shared<std::string>();
    auto spec = std::make_shared<std::string>("head");
    auto file = std::make_shared<std::string>();
    c->add_option("brain", *name)->required();
    c->add_option("version", *spec)->capture_default_str();
    c->add_option("-o,--output", *file, "brain file to write")->required();
    c->callback([&ctx, name, spec, file] {
      require_brain_file_folder(*file);
      const proto::Pulled pulled = ctx.registry().pull(*name, *spec);
      write_brain_file(*file, pulled.state());
      if (!ctx.print_json(pulled.version()))
        fmt::print("{} {} -> {}\n", *name, short_id(pulled.version().id()), *file);
    });
  }
  {
    auto* c = version->add_subcommand("push", "a brain file as a new version on top of --parent");
    auto name = std::make_shared<std::string>();
    auto file = std::make_shared<std::string>();
    auto parent = std::make_shared<std::string>();
    auto message = std::make_shared<std::string>();
    auto branch = std::make_shared<std::string>();
    c->add_option("brain", *name)->required();
    c->add_option("file", *file)->required()->check(CLI::ExistingFile);
    c->add_option("--parent", *parent, "the version the file grew from (full id)")->required();
    c->add_option("--message", *message);
    c->add_option("--branch-on-conflict", *branch,
                  "if head has moved on, keep the push under this ref instead of refusing it");
    c->callback([&ctx, name, file, parent, message, branch] {
      const proto::BrainState state = read_brain_file(*file);
      client::Push push(*name, state, *parent);
      push.message = *message;
      push.branch_on_conflict = *branch;
      const proto::Pushed p = ctx.registry().push(push);
      if (ctx.print_json(p)) return;
      fmt::print("{} {}{}\n", p.new_version() ? "pushed" : "already stored",
                 short_id(p.version().id()), p.ref().empty() ? "" : " (" + p.ref() + ")");
    });
  }
}

}  // namespace flocke::cli
