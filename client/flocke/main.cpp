// flocke: the command line for people and scripts. Exit status 0 ok, 1 failed (the
// server refused, or it cannot be reached), 2 bad usage.
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include "client/flocke/cli_context.h"
#include "proto/wire_defaults.h"

namespace {

// One line a person can act on, for the errors people meet most.
std::string advice(const flocke::Error& e, const flocke::cli::CliContext& ctx) {
  switch (e.kind()) {
    case flocke::ErrorKind::kUnavailable:
      return std::string(e.what()) +
             " (is flocke-server running? pass --server or set FLOCKE_SERVER)";
    case flocke::ErrorKind::kUnauthenticated: return std::string(e.what());
    default: (void)ctx; return e.what();
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace flocke::cli;
  CliContext ctx;
  CLI::App app{"flocke: brains, versions, sessions, jobs and robots on a flocke-server"};
  app.require_subcommand(1);
  app.fallthrough();  // global options may follow the verb (flocke brain list --json)
  app.add_option(
      "--server", ctx.server,
      std::string("HOST:PORT [$FLOCKE_SERVER, else ") + flocke::wire::kDefaultServer + "]");
  app.add_option("--token", ctx.token,
                 "access token [$FLOCKE_TOKEN, else ./flocke-data/admin.token]");
  app.add_option("--data", ctx.data_dir, "the local server's data folder, for its admin.token")
      ->capture_default_str();
  app.add_flag("--json", ctx.json, "print the reply as JSON (api.proto's field names) for scripts");
  app.add_flag("--tls", ctx.tls, "the server speaks TLS");
  app.add_option("--tls-ca", ctx.tls_ca, "trust these certificates for --tls (PEM)");
  app.add_option("--timeout", ctx.timeout_s, "seconds to wait for an answer")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            // Not CLI::Range: NaN passes its comparisons.
            const double s = std::strtod(text.c_str(), nullptr);
            return s >= 0.1 && s <= 86400.0 ? "" : "must be 0.1 to 86400 seconds";
          },
          "SECONDS"));
  add_brain_commands(app, ctx);
  add_version_commands(app, ctx);
  add_session_commands(app, ctx);
  add_job_commands(app, ctx);
  add_account_commands(app, ctx);
  add_server_commands(app, ctx);
#ifdef FLOCKE_HAVE_MUJOCO
  add_ab_command(app, ctx);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  } catch (const flocke::Error& e) {
    fmt::print(stderr, "flocke: {}\n", advice(e, ctx));
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocke: {}\n", e.what());
    return 1;
  }
  return 0;
}
