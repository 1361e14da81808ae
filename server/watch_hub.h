// Who is watching what, and which connection holds a live session: job progress and a
// session's frames fan out to every watcher; a stop request reaches the robot. Watchers
// are held weakly, so a closed connection simply drops out.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "server/event_sink.h"

namespace flocke::server {

class WatchHub {
 public:
  struct Watcher {
    std::weak_ptr<EventSink> sink;
    std::uint64_t request_id = 0;
  };

  void watch_job(std::int64_t job, Watcher watcher);
  // Dashboards: every job's progress, and the fleet's events (droppable both).
  void watch_all_jobs(Watcher watcher);
  void watch_fleet(Watcher watcher);
  // Stamps the time when the event has none.
  void publish_fleet(proto::FleetEvent event);
  void watch_session(std::int64_t session, Watcher watcher);
  // A dashboard's unwatch (a wire watch ends with its connection).
  void unwatch_session(std::int64_t session, const EventSink* sink);
  // Progress is droppable (a later one says more); the end is not, and ends the watch.
  void publish_job(std::int64_t job, const proto::Event& event, bool final);
  void publish_frames(std::int64_t session, const proto::FrameBatch& batch);
  void end_session_watch(std::int64_t session, const std::string& reason);

  // The connection that started or resumed a live session; a stop goes there.
  void attach_robot(std::int64_t session, Watcher robot);
  void detach_robot(std::int64_t session);
  // Sends the stop to the robot if it is connected, and keeps it for when it resumes;
  // returns whether a robot was reached now.
  bool request_stop(std::int64_t session, const proto::StopRequested& stop);
  std::size_t attached_robots();
  std::size_t session_watchers(std::int64_t session);
  // A live session's newest frame published (the fleet page's live figures).
  std::optional<proto::Frame> last_frame(std::int64_t session);

 private:
  static void send_all(std::vector<Watcher>& watchers, proto::Event event, bool droppable);
  static void send_one(const Watcher& watcher, proto::Event event);
  // Tells the session's robot how many watch it, when that went from or to none: the
  // robot sends its spikes only while somebody watches. Called with the mutex held.
  void tell_robot_watchers(std::int64_t session, std::size_t before, std::size_t after);
  std::mutex mutex_;
  std::map<std::int64_t, std::vector<Watcher>> jobs_;
  std::map<std::int64_t, std::vector<Watcher>> sessions_;
  std::map<std::int64_t, Watcher> robots_;
  std::map<std::int64_t, proto::StopRequested> pending_stops_;
  std::vector<Watcher> all_jobs_;
  std::vector<Watcher> fleet_;
  std::map<std::int64_t, proto::Frame> last_frames_;
};

}  // namespace flocke::server
