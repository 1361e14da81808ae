// Which robots are here: how many connections each has open and when it was last heard
// (its Hello, its frames). Kept in memory: a restarted server knows robots again as they
// reconnect. A robot's first connection and its last close are fleet events.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "server/watch_hub.h"

namespace flocke::server {

struct RobotPresence {
  int connections = 0;
  std::int64_t last_seen_unix_ms = 0;
};

class FleetPresence {
 public:
  explicit FleetPresence(WatchHub& hub) : hub_(hub) {}
  void connected(const std::string& robot);
  void gone(const std::string& robot);
  void seen(const std::string& robot);
  std::map<std::string, RobotPresence> snapshot();

 private:
  WatchHub& hub_;
  std::mutex mutex_;
  std::map<std::string, RobotPresence> robots_;
};

}  // namespace flocke::server
