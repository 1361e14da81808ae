// A browser's dashboard as the server meets it, for flocke-load --dashboards: it logs in
// (POST /api/v1/login), opens the live WebSocket and watches one robot's session (reading
// every message, as a browser does), and reads what the fleet page shows (robots, live and
// recent sessions, the server's figures) as the page does: every `poll_s` (the page: 10 s),
// and after a fleet event, at most once a second. Blocking Beast calls on two threads of
// its own; stop() ends both.
#pragma once

#include <sys/socket.h>

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "../server/http_client.h"

namespace flocke::load {

class Dashboard {
 public:
  struct Stats {
    std::uint64_t messages = 0;  // WebSocket messages read
    std::uint64_t bytes = 0;
    std::uint64_t frames = 0;  // frames in them
    std::uint64_t polls = 0;   // fleet page reads, all four answered 200
    bool watching = false;     // the watch was answered
    std::string error;         // why it stopped early, if it did
  };

  Dashboard(unsigned http_port, std::string token, std::int64_t session, double poll_s)
      : port_(http_port), token_(std::move(token)), session_(session), poll_s_(poll_s) {}
  ~Dashboard() { stop(); }

  void start() {
    reader_ = std::thread([this] { read_live(); });
    poller_ = std::thread([this] { poll_fleet(); });
  }
  void stop() {
    stopping_ = true;
    const int fd = socket_fd_.load();
    if (fd >= 0) ::shutdown(fd, SHUT_RDWR);  // wakes the blocked read
    if (reader_.joinable()) reader_.join();
    if (poller_.joinable()) poller_.join();
  }
  const Stats& stats() const { return stats_; }  // after stop()

 private:
  void read_live() {
    try {
      const auto login = testing::http_request(port_, "POST", "/api/v1/login",
                                               nlohmann::json{{"token", token_}}.dump());
      const std::string set = login.header("Set-Cookie");
      cookie_ = set.substr(0, set.find(';'));
      logged_in_ = true;
      testing::LiveClient live(port_, cookie_);
      socket_fd_ = live.native_handle();
      live.send(nlohmann::json{{"watch_session", std::to_string(session_)}}.dump());
      while (!stopping_) {
        const std::string m = live.next(std::chrono::hours(1));
        if (m.empty()) break;
        ++stats_.messages;
        stats_.bytes += m.size();
        if (m.rfind("{\"watching\"", 0) == 0) stats_.watching = true;
        if (m.rfind("{\"fleet\"", 0) == 0) fleet_event_ = true;
        if (m.rfind("{\"frames\"", 0) == 0) {
          const auto j = nlohmann::json::parse(m, nullptr, false);
          if (j.is_object()) stats_.frames += j["frames"]["frames"].size();
        }
      }
    } catch (const std::exception& e) {
      if (!stopping_) stats_.error = e.what();
    }
  }

  void poll_fleet() {
    using Clock = std::chrono::steady_clock;
    auto last = Clock::now() - std::chrono::hours(1);
    while (!stopping_) {
      const double since_s = std::chrono::duration<double>(Clock::now() - last).count();
      if (logged_in_ && (since_s >= poll_s_ || (fleet_event_ && since_s >= 1.0))) {
        last = Clock::now();
        fleet_event_ = false;
        try {
          bool all_ok = true;
          for (const char* target : {"/api/v1/robots", "/api/v1/sessions?live_only=true",
                                     "/api/v1/sessions?limit=12", "/api/v1/server"}) {
            all_ok &=
                testing::http_request(port_, "GET", target, "", {{"Cookie", cookie_}}).status ==
                200;
          }
          stats_.polls += all_ok;
        } catch (const std::exception&) {
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }

  unsigned port_;
  std::string token_;
  std::int64_t session_;
  double poll_s_;
  std::string cookie_;
  std::atomic<bool> fleet_event_{false};
  std::atomic<bool> logged_in_{false};
  std::atomic<bool> stopping_{false};
  std::atomic<int> socket_fd_{-1};
  std::thread reader_, poller_;
  Stats stats_;
};

}  // namespace flocke::load
