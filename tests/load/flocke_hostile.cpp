// flocke-hostile: how much of a flocke-server's memory a few hostile clients can hold. It
// runs one pattern against a running server and reports the server's VmRSS (from
// /proc/PID/status) before the pattern, at its peak while the pattern holds (sampled
// every 5 ms), and after its connections are closed and --settle seconds have passed.
// Patterns (issue 23):
//   headers      --connections N connections send a 4-byte header announcing
//                --announce bytes and nothing else, and are held --hold seconds;
//   read-frames  a session of --frames frames is stored, then --connections C each send
//                --requests R ReadFrames (limit --frames) and read nothing for --hold s;
//   pings        one connection sends --pings Pings and reads nothing, until the server
//                takes no more for 2 s.
// It measures; it asserts nothing. Exit status 2 when it cannot run.
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "../server/raw_client.h"
#include "../server/server_probes.h"
#include "proto/api.pb.h"
#include "proto/framing.h"

namespace {

using flocke::testing::PeakResidentBytes;
using flocke::testing::RawClient;
namespace proto = flocke::proto;

struct Options {
  std::string pattern;
  std::string server = "127.0.0.1:7433";
  std::string token_file;
  int server_pid = 0;
  int connections = 1;
  std::uint32_t announce = 64u << 20;
  int requests = 150;
  int frames = 20000;
  long pings = 2'000'000;
  double hold_s = 5;
  double settle_s = 2;
  bool json = false;
};

double mb(std::int64_t bytes) { return static_cast<double>(bytes) / (1 << 20); }

std::string read_token(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  in >> token;
  return token;
}

// One request on an admin connection, answered (the next envelope with its id).
proto::Envelope call(RawClient& c, std::uint64_t id, const proto::Request& r) {
  c.send_request(id, r);
  for (;;) {
    auto e = c.read(std::chrono::seconds(60));
    if (!e) throw std::runtime_error("no answer from the server");
    if (e->request_id() != id || e->has_event()) continue;
    if (e->has_error()) throw std::runtime_error("the server refused set-up: " + e->error().message());
    return *e;
  }
}

// A session of `frames` frames (12 joints each, like a robot's), on brain "hostile".
std::int64_t stored_session(RawClient& admin, int frames) {
  proto::Request r;
  r.mutable_create_brain()->set_name("hostile");
  r.mutable_create_brain()->set_body("freenove");
  admin.send_request(2, r);
  admin.read(std::chrono::seconds(60));  // made, or there already
  proto::Request start;
  start.mutable_start_session()->set_brain("hostile");
  const std::int64_t session = call(admin, 3, start).response().session_started().session().id();
  for (int first = 0; first < frames; first += 10000) {
    proto::Request a;
    a.mutable_append_frames()->set_session_id(session);
    auto* batch = a.mutable_append_frames()->mutable_batch();
    batch->set_first_sequence(static_cast<std::uint64_t>(first));
    for (int i = first; i < std::min(frames, first + 10000); ++i) {
      proto::Frame* f = batch->add_frames();
      f->set_sequence(static_cast<std::uint64_t>(i));
      f->set_time_s(0.02 * i);
      for (int j = 0; j < 12; ++j) {
        f->add_joint_angle_rad(0.001f * static_cast<float>((i * 7 + j) % 997));
        f->add_joint_velocity_rad_s(0.01f * static_cast<float>(j));
        f->add_command(0.002f * static_cast<float>(j));
      }
      f->set_competence(0.5f);
      f->set_dopamine(0.6f);
    }
    call(admin, 4 + static_cast<std::uint64_t>(first), a);
  }
  return session;
}

std::string header_announcing(std::uint32_t length) {
  const auto h = flocke::framing::encode_header(length);
  return std::string(h.begin(), h.end());
}

void hold_for(double seconds) {
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"flocke-hostile: the server memory a hostile pattern holds (before, peak, after)"};
  app.add_option("pattern", o.pattern, "headers | read-frames | pings")
      ->required()
      ->check(CLI::IsMember({"headers", "read-frames", "pings"}));
  app.add_option("--server", o.server, "the server, 127.0.0.1:PORT (this machine only)")
      ->capture_default_str();
  app.add_option("--token-file", o.token_file, "an admin token (DATA/admin.token)")->required();
  app.add_option("--server-pid", o.server_pid, "the server's process, for its VmRSS")->required();
  app.add_option("--connections", o.connections, "hostile connections")->capture_default_str();
  app.add_option("--announce", o.announce, "headers: the length each header announces")
      ->capture_default_str();
  app.add_option("--requests", o.requests, "read-frames: ReadFrames per connection")
      ->capture_default_str();
  app.add_option("--frames", o.frames, "read-frames: frames stored and asked for")
      ->capture_default_str();
  app.add_option("--pings", o.pings, "pings: Pings sent")->capture_default_str();
  app.add_option("--hold", o.hold_s, "seconds the pattern holds its connections")
      ->capture_default_str();
  app.add_option("--settle", o.settle_s, "seconds after closing before 'after' is read")
      ->capture_default_str();
  app.add_flag("--json", o.json, "one JSON object");
  CLI11_PARSE(app, argc, argv);

  try {
    if (rlimit files{}; ::getrlimit(RLIMIT_NOFILE, &files) == 0) {
      files.rlim_cur = files.rlim_max;
      ::setrlimit(RLIMIT_NOFILE, &files);
    }
    if (o.server.rfind("127.0.0.1:", 0) != 0)
      throw std::runtime_error("--server must be 127.0.0.1:PORT: the patterns run on this machine");
    const unsigned port = static_cast<unsigned>(std::stoul(o.server.substr(10)));
    const std::string token = read_token(o.token_file);
    if (token.empty()) throw std::runtime_error("no token in " + o.token_file);
    RawClient admin(port);
    admin.hello(token);
    if (!admin.read() ) throw std::runtime_error("the server does not answer Hello");
    std::int64_t session = 0;
    if (o.pattern == "read-frames") session = stored_session(admin, o.frames);
    hold_for(1);  // what set-up left behind settles

    const double before = mb(flocke::testing::resident_bytes(o.server_pid));
    double peak = 0;
    std::string detail;
    {
      PeakResidentBytes sampler(o.server_pid);
      std::vector<std::unique_ptr<RawClient>> clients;
      if (o.pattern == "headers") {
        const std::string header = header_announcing(o.announce);
        int answered = 0;
        for (int i = 0; i < o.connections; ++i) {
          clients.push_back(std::make_unique<RawClient>(port, 4096));
          clients.back()->write_bytes(header);
        }
        hold_for(o.hold_s);
        for (auto& c : clients) answered += c->read(std::chrono::milliseconds(50)).has_value();
        detail = fmt::format("{} connections announcing {} bytes, {} answered (refused)",
                             o.connections, o.announce, answered);
      } else if (o.pattern == "read-frames") {
        std::string requests;
        for (int i = 0; i < o.requests; ++i) {
          proto::Envelope e;
          e.set_request_id(static_cast<std::uint64_t>(i + 2));
          e.mutable_request()->mutable_read_frames()->set_session_id(session);
          e.mutable_request()->mutable_read_frames()->set_limit(static_cast<std::uint32_t>(o.frames));
          flocke::framing::append_record(e, requests);
        }
        for (int c = 0; c < o.connections; ++c) {
          clients.push_back(std::make_unique<RawClient>(port, 4096));
          clients.back()->hello(token);
          clients.back()->read();
          clients.back()->write_for(requests, std::chrono::seconds(2));
        }
        hold_for(o.hold_s);
        detail = fmt::format("{} connections x {} ReadFrames of {} frames, unread", o.connections,
                             o.requests, o.frames);
      } else {
        clients.push_back(std::make_unique<RawClient>(port, 4096));
        clients.back()->hello(token);
        clients.back()->read();
        std::string pings;
        for (long i = 0; i < o.pings; ++i) {
          proto::Envelope e;
          e.set_request_id(static_cast<std::uint64_t>(i + 2));
          e.mutable_request()->mutable_ping();
          flocke::framing::append_record(e, pings);
        }
        std::size_t written = 0;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (written < pings.size() && std::chrono::steady_clock::now() < deadline) {
          const std::size_t n = clients.back()->write_for(pings.substr(written), std::chrono::seconds(2));
          if (n == 0) break;
          written += n;
        }
        detail = fmt::format("{} pings ({} bytes), {} bytes taken by the server, unread", o.pings,
                             pings.size(), written);
      }
      peak = mb(sampler.peak());
    }  // the connections close here
    hold_for(o.settle_s);
    const double after = mb(flocke::testing::resident_bytes(o.server_pid));
    if (o.json) {
      std::printf("%s\n", nlohmann::json{{"pattern", o.pattern},
                                         {"detail", detail},
                                         {"rss_before_mb", before},
                                         {"rss_peak_mb", peak},
                                         {"rss_after_mb", after},
                                         {"peak_growth_mb", peak - before},
                                         {"after_growth_mb", after - before}}
                              .dump()
                              .c_str());
    } else {
      std::printf("%s: %s\n  RSS before %.1f MB, peak %.1f MB (%+.1f), after %.1f MB (%+.1f)\n",
                  o.pattern.c_str(), detail.c_str(), before, peak, peak - before, after,
                  after - before);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flocke-hostile: %s\n", e.what());
    return 2;
  }
}
