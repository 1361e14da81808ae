// flocke-wire-bench: pull and push of a brain over loopback against a real flocke-server
// (in this process, its own threads and store in a temp folder), as a robot does them at
// the start and end of a session. Prints p50, p99 and max per operation; asserts nothing.
// With --pull-from it only pulls a brain from a server already running, through the typed
// client API: the C++ baseline of tests/bench/python_bench.py.
#include <fmt/core.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

#include "client/lib/registry.h"
#include "client/lib/server_connection.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "models/body_description.h"
#include "models/brain_defaults.h"
#include "server/server.h"

namespace {

using Clock = std::chrono::steady_clock;

void report(const char* what, std::vector<double> ms, std::size_t bytes) {
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[static_cast<std::size_t>(q * (ms.size() - 1))]; };
  fmt::print("{:<5} {} x {:.0f} kB: p50 {:.2f} ms  p90 {:.2f} ms  p99 {:.2f} ms  max {:.2f} ms\n",
             what, ms.size(), bytes / 1e3, at(0.5), at(0.9), at(0.99), ms.back());
}

// `rounds` pulls of `brain`'s head from the server at `address`.
int pull_from(const std::string& address, const std::string& token, const std::string& brain,
              int rounds) {
  flocke::client::ConnectOptions o;
  o.server = address;
  o.token = token;
  auto registry = flocke::client::Registry::connect(o);
  std::vector<double> pull_ms;
  std::size_t bytes = 0;
  for (int i = 0; i < rounds; ++i) {
    const auto t0 = Clock::now();
    const auto pulled = registry.pull(brain);
    pull_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    bytes = pulled.state().ByteSizeLong();
  }
  report("pull", pull_ms, bytes);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flocke-wire-bench: pull and push of a brain over loopback, p50/p99"};
  std::string body = "freenove";
  int rounds = 300;
  double fraction = 0.01;
  app.add_option("--body", body, "freenove (freenove-560) or go2")->capture_default_str();
  app.add_option("--rounds", rounds, "pushes, then as many pulls")->capture_default_str();
  app.add_option("--changed", fraction, "fraction of weights a session changes")->capture_default_str();
  std::string pull_server, token, pull_brain;
  auto* external = app.add_option("--pull-from", pull_server,
                                  "only pull --brain from this running server (HOST:PORT)");
  app.add_option("--token", token, "the server's token, for --pull-from")->needs(external);
  app.add_option("--brain", pull_brain, "the brain to pull, for --pull-from")->needs(external);
  CLI11_PARSE(app, argc, argv);
  if (!pull_server.empty()) {
    try {
      return pull_from(pull_server, token, pull_brain, rounds);
    } catch (const std::exception& e) {
      fmt::print(stderr, "flocke-wire-bench: {}\n", e.what());
      return 1;
    }
  }

  const auto dir = std::filesystem::temp_directory_path() / ("flocke-wire-bench-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  flocke::server::ServerConfig config;
  config.data_dir = dir;
  config.listen = {"127.0.0.1", 0};
  config.http.reset();
  config.workers = 0;
  flocke::server::Server server(config);
  std::thread serving([&] { server.run(false); });

  flocke::client::ConnectOptions o;
  o.server = "127.0.0.1:" + std::to_string(server.port());
  std::ifstream(server.admin_token_file()) >> o.token;
  auto c = flocke::client::ServerConnection::open(o);

  const flocke::Brain brain(flocke::default_brain_config(flocke::body_description_by_name(body)));
  flocke::proto::BrainState state = flocke::save_brain_state(brain);
  flocke::proto::Request create;
  create.mutable_create_brain()->set_name("bench");
  create.mutable_create_brain()->set_body(body);
  std::string head = c->call(create).brain().head().id();
  flocke::proto::Tensor* weights = nullptr;
  for (auto& t : *state.mutable_tensors())
    if (t.name() == "topology.weight") weights = &t;

  std::mt19937 rng(1);
  std::vector<double> push_ms, pull_ms;
  for (int i = 0; i < rounds; ++i) {
    // What a session leaves: a few weights moved, the counters on.
    std::uniform_int_distribution<int> pick(0, weights->floats_size() - 1);
    for (int k = 0; k < static_cast<int>(fraction * weights->floats_size()) + 1; ++k)
      weights->set_floats(pick(rng), weights->floats(pick(rng)) + 0.001f);
    state.mutable_counters()->set_total_steps(state.counters().total_steps() + 3000);
    flocke::proto::Request push;
    push.mutable_push()->set_brain("bench");
    push.mutable_push()->set_parent(head);
    *push.mutable_push()->mutable_state() = state;
    const auto t0 = Clock::now();
    head = c->call(push).pushed().version().id();
    push_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  for (int i = 0; i < rounds; ++i) {
    flocke::proto::Request pull;
    pull.mutable_pull()->set_brain("bench");
    const auto t0 = Clock::now();
    const auto pulled = c->call(pull);
    pull_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (pulled.pulled().version().id() != head) return 1;
  }
  fmt::print("{} brain ({}), {} % of weights changed per push, over loopback:\n", body,
             state.topology_preset(), 100 * fraction);
  report("push", push_ms, state.ByteSizeLong());
  report("pull", pull_ms, state.ByteSizeLong());
  c.reset();
  server.stop();
  serving.join();
  std::filesystem::remove_all(dir);
  return 0;
}
