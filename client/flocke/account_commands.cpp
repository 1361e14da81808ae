// flocke robot ... and flocke user ...: add (the token is shown once), list, grant and
// revoke brains (robots), rotate a token, remove; flocke server status.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include "client/flocke/cli_context.h"

namespace flocke::cli {
namespace {

void print_token(const CliContext& ctx, const std::string& name, const std::string& token) {
  proto::Token t;  // the wire's shape, for --json
  t.set_name(name);
  t.set_token(token);
  if (ctx.print_json(t)) return;
  fmt::print("{}\n", t.token());
  fmt::print(stderr, "the token of '{}': shown this once, the server keeps only its hash\n",
             t.name());
}

void add_principal_commands(CLI::App& parent, CliContext& ctx, const std::string& kind) {
  const bool robot = kind == "robot";
  auto* noun =
      parent.add_subcommand(kind, robot ? "robots: add, list, grant, revoke, rotate, remove"
                                        : "users: add, list, rotate, remove");
  noun->require_subcommand(1);
  {
    auto* c = noun->add_subcommand("add", "a new " + kind + " and its token");
    auto name = std::make_shared<std::string>();
    auto role = std::make_shared<std::string>(robot ? "robot" : "viewer");
    auto brains = std::make_shared<std::vector<std::string>>();
    c->add_option("name", *name)->required();
    if (robot) {
      c->add_option("--brain", *brains, "grant it this brain (repeatable)");
    } else {
      c->add_option("--role", *role, "viewer or admin")
          ->capture_default_str()
          ->check(CLI::IsMember({"viewer", "admin"}));
    }
    c->callback([&ctx, kind, name, role, brains] {
      const std::string token = ctx.registry().add_principal(*name, kind, *role);
      for (const auto& b : *brains) ctx.registry().grant(*name, b);
      print_token(ctx, *name, token);
    });
  }
  {
    auto* c = noun->add_subcommand("list", "every " + kind);
    c->callback([&ctx, kind] {
      proto::PrincipalList mine;
      const proto::PrincipalList all = ctx.registry().principals();
      for (const auto& p : all.principals())
        if (p.kind() == (kind == "robot" ? "robot" : "user")) *mine.add_principals() = p;
      if (ctx.print_json(mine)) return;
      std::vector<std::vector<std::string>> rows;
      for (const auto& p : mine.principals()) {
        rows.push_back({p.name(), p.role(), local_time(p.created_unix_ms()),
                        p.grants().empty() ? "-" : fmt::format("{}", fmt::join(p.grants(), ","))});
      }
      print_table({"NAME", "ROLE", "CREATED", "BRAINS"}, rows);
    });
  }
  if (robot) {
    for (const bool grant : {true, false}) {
      auto* c =
          noun->add_subcommand(grant ? "grant" : "revoke",
                               grant ? "let a robot reach a brain" : "take a brain from a robot");
      auto name = std::make_shared<std::string>();
      auto brain = std::make_shared<std::string>();
      c->add_option("name", *name)->required();
      c->add_option("brain", *brain)->required();
      c->callback([&ctx, grant, name, brain] {
        if (grant)
          ctx.registry().grant(*name, *brain);
        else
          ctx.registry().revoke(*name, *brain);
        if (!ctx.print_json(proto::Done()))
          fmt::print("{} {} {}\n", *name, grant ? "may now reach" : "may no longer reach", *brain);
      });
    }
  }
  {
    auto* c = noun->add_subcommand("rotate", "a new token; the old one stops working");
    auto name = std::make_shared<std::string>();
    c->add_option("name", *name)->required();
    c->callback([&ctx, name] { print_token(ctx, *name, ctx.registry().rotate_token(*name)); });
  }
  {
    auto* c = noun->add_subcommand("remove", "remove a " + kind + " and its token");
    auto name = std::make_shared<std::string>();
    c->add_option("name", *name)->required();
    c->callback([&ctx, name] {
      ctx.registry().remove_principal(*name);
      if (!ctx.print_json(proto::Done())) fmt::print("removed {}\n", *name);
    });
  }
}

}  // namespace

void add_account_commands(CLI::App& app, CliContext& ctx) {
  add_principal_commands(app, ctx, "robot");
  add_principal_commands(app, ctx, "user");
}

void add_server_commands(CLI::App& app, CliContext& ctx) {
  auto* server = app.add_subcommand("server", "the server itself");
  server->require_subcommand(1);
  auto* status = server->add_subcommand("status", "is it up, and how busy");
  status->callback([&ctx] {
    const proto::ServerStatus s = ctx.registry().server_status();
    if (ctx.print_json(s)) return;
    const auto& hello = ctx.registry().hello();
    fmt::print("{} at {}, up {:.0f} s; you are {} ({})\n", s.server(),
               ctx.server.empty() ? client::default_server() : ctx.server, s.uptime_s(),
               hello.principal(), hello.role());
    fmt::print("  {} brains, {} connections, {} live sessions, {} jobs queued, {} running\n",
               s.brains(), s.connections(), s.live_sessions(), s.queued_jobs(), s.running_jobs());
    fmt::print("  store {:.1f} MB{}\n", s.store_bytes() / 1e6,
               s.data_dir().empty() ? "" : " in " + s.data_dir());
  });
}

}  // namespace flocke::cli
