// What every flocke command shares: the global options, the connection (opened on first
// use), and the output helpers: a table for people, the reply's JSON for scripts.
#pragma once

#include <CLI/CLI.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/lib/registry.h"
#include "client/lib/server_connection.h"
#include "proto/api.pb.h"

namespace flocke::cli {

struct CliContext {
  std::string server;
  std::string token;
  std::string data_dir = "flocke-data";
  bool json = false;
  bool tls = false;
  std::string tls_ca;
  double timeout_s = 60;
  std::optional<client::Registry> registry_;  // connected on first use

  // The server, through the typed API, on the command's one connection.
  client::Registry& registry();
  client::ServerConnection& connect() { return registry().connection(); }
  // The server, token and TLS settings every verb uses (Error(kUnauthenticated): no token).
  client::ConnectOptions connect_options() const;
  // --json: prints the message as JSON (proto field names, every field); else nothing.
  bool print_json(const google::protobuf::Message& message) const;
};

// A table with a header row, columns padded to their widest cell.
void print_table(const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows);
std::string short_id(const std::string& version_id);  // 12 digits, or "-"
std::string local_time(std::int64_t unix_ms);
std::string json_of(const google::protobuf::Message& message);

// Each adds its noun's subcommands; the callback runs the verb.
void add_brain_commands(CLI::App& app, CliContext& context);
void add_version_commands(CLI::App& app, CliContext& context);
void add_session_commands(CLI::App& app, CliContext& context);
void add_job_commands(CLI::App& app, CliContext& context);
void add_account_commands(CLI::App& app, CliContext& context);  // robot, user
void add_server_commands(CLI::App& app, CliContext& context);
void add_ab_command(CLI::App& app, CliContext& context);  // needs the MuJoCo backend

}  // namespace flocke::cli
