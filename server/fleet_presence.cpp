// Presence counts, and the events at their edges.
#include "server/fleet_presence.h"

#include <chrono>

namespace flocke::server {
namespace {

std::int64_t now_unix_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void publish(WatchHub& hub, const char* kind, const std::string& robot) {
  proto::FleetEvent event;
  event.set_kind(kind);
  event.set_robot(robot);
  hub.publish_fleet(std::move(event));
}

}  // namespace

void FleetPresence::connected(const std::string& robot) {
  bool first = false;
  {
    std::lock_guard lock(mutex_);
    RobotPresence& p = robots_[robot];
    first = p.connections++ == 0;
    p.last_seen_unix_ms = now_unix_ms();
  }
  if (first) publish(hub_, "robot_connected", robot);
}

void FleetPresence::gone(const std::string& robot) {
  bool last = false;
  {
    std::lock_guard lock(mutex_);
    const auto it = robots_.find(robot);
    if (it == robots_.end() || it->second.connections == 0) return;
    last = --it->second.connections == 0;
    it->second.last_seen_unix_ms = now_unix_ms();
  }
  if (last) publish(hub_, "robot_gone", robot);
}

void FleetPresence::seen(const std::string& robot) {
  std::lock_guard lock(mutex_);
  robots_[robot].last_seen_unix_ms = now_unix_ms();
}

std::map<std::string, RobotPresence> FleetPresence::snapshot() {
  std::lock_guard lock(mutex_);
  return robots_;
}

}  // namespace flocke::server
