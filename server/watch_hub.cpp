// Fan-out of events to watchers.
#include "server/watch_hub.h"

#include <algorithm>
#include <chrono>

namespace flocke::server {

void WatchHub::send_all(std::vector<Watcher>& watchers, proto::Event event, bool droppable) {
  std::erase_if(watchers, [](const Watcher& w) { return w.sink.expired(); });
  if (watchers.empty()) return;
  // Serialised once: a watcher costs a pointer, not a copy, and one that is behind only
  // a counter (its connection skips it before anything is queued).
  const auto shared = share_event(std::move(event));
  for (const Watcher& w : watchers) {
    if (auto sink = w.sink.lock()) sink->deliver(w.request_id, shared, droppable);
  }
}

void WatchHub::send_one(const Watcher& watcher, proto::Event event) {
  if (auto sink = watcher.sink.lock())
    sink->deliver(watcher.request_id, share_event(std::move(event)), false);
}

void WatchHub::watch_job(std::int64_t job, Watcher watcher) {
  std::lock_guard lock(mutex_);
  jobs_[job].push_back(std::move(watcher));
}

void WatchHub::tell_robot_watchers(std::int64_t session, std::size_t before, std::size_t after) {
  if ((before == 0) == (after == 0)) return;
  const auto robot = robots_.find(session);
  if (robot == robots_.end()) return;
  proto::Event event;
  event.mutable_watchers()->set_session_id(session);
  event.mutable_watchers()->set_count(static_cast<std::uint32_t>(after));
  send_one(robot->second, std::move(event));
}

void WatchHub::watch_session(std::int64_t session, Watcher watcher) {
  std::lock_guard lock(mutex_);
  auto& watchers = sessions_[session];
  std::erase_if(watchers, [](const Watcher& w) { return w.sink.expired(); });
  const std::size_t before = watchers.size();
  watchers.push_back(std::move(watcher));
  tell_robot_watchers(session, before, watchers.size());
}

void WatchHub::unwatch_session(std::int64_t session, const EventSink* sink) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session);
  if (it == sessions_.end()) return;
  const std::size_t before = it->second.size();
  std::erase_if(it->second, [sink](const Watcher& w) {
    const auto held = w.sink.lock();
    return !held || held.get() == sink;
  });
  tell_robot_watchers(session, before, it->second.size());
  if (it->second.empty()) sessions_.erase(it);
}

void WatchHub::watch_all_jobs(Watcher watcher) {
  std::lock_guard lock(mutex_);
  all_jobs_.push_back(std::move(watcher));
}

void WatchHub::watch_fleet(Watcher watcher) {
  std::lock_guard lock(mutex_);
  fleet_.push_back(std::move(watcher));
}

void WatchHub::publish_fleet(proto::FleetEvent fleet_event) {
  if (fleet_event.at_unix_ms() == 0) {
    fleet_event.set_at_unix_ms(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
  }
  std::lock_guard lock(mutex_);
  if (fleet_.empty()) return;
  proto::Event event;
  *event.mutable_fleet() = std::move(fleet_event);
  send_all(fleet_, std::move(event), true);
}

void WatchHub::publish_job(std::int64_t job, const proto::Event& event, bool final) {
  std::lock_guard lock(mutex_);
  if (!all_jobs_.empty()) send_all(all_jobs_, event, true);
  const auto it = jobs_.find(job);
  if (it == jobs_.end()) return;
  send_all(it->second, event, !final);
  if (final) jobs_.erase(it);
}

void WatchHub::publish_frames(std::int64_t session, const proto::FrameBatch& batch) {
  std::lock_guard lock(mutex_);
  if (batch.frames_size() > 0) last_frames_[session] = batch.frames(batch.frames_size() - 1);
  const auto it = sessions_.find(session);
  if (it == sessions_.end()) return;
  const std::size_t before = it->second.size();
  proto::Event event;
  *event.mutable_frames() = batch;
  send_all(it->second, std::move(event), true);
  tell_robot_watchers(session, before, it->second.size());  // the last one closed
  if (it->second.empty()) sessions_.erase(it);
}

void WatchHub::end_session_watch(std::int64_t session, const std::string& reason) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session);
  if (it != sessions_.end()) {
    proto::Event event;
    event.mutable_watch_ended()->set_reason(reason);
    send_all(it->second, event, false);
    sessions_.erase(it);
  }
  robots_.erase(session);
  pending_stops_.erase(session);
  last_frames_.erase(session);
}

void WatchHub::attach_robot(std::int64_t session, Watcher robot) {
  std::lock_guard lock(mutex_);
  robots_[session] = robot;
  if (const auto w = sessions_.find(session); w != sessions_.end()) {
    std::erase_if(w->second, [](const Watcher& x) { return x.sink.expired(); });
    tell_robot_watchers(session, 0, w->second.size());  // a resumed robot learns it anew
  }
  if (const auto stop = pending_stops_.find(session); stop != pending_stops_.end()) {
    proto::Event event;
    *event.mutable_stop() = stop->second;
    send_one(robot, std::move(event));
  }
}

void WatchHub::detach_robot(std::int64_t session) {
  std::lock_guard lock(mutex_);
  robots_.erase(session);
}

bool WatchHub::request_stop(std::int64_t session, const proto::StopRequested& stop) {
  std::lock_guard lock(mutex_);
  pending_stops_[session] = stop;
  const auto it = robots_.find(session);
  if (it == robots_.end() || it->second.sink.expired()) return false;
  proto::Event event;
  *event.mutable_stop() = stop;
  send_one(it->second, std::move(event));
  return true;
}

std::size_t WatchHub::attached_robots() {
  std::lock_guard lock(mutex_);
  return static_cast<std::size_t>(std::count_if(
      robots_.begin(), robots_.end(), [](const auto& r) { return !r.second.sink.expired(); }));
}

std::size_t WatchHub::session_watchers(std::int64_t session) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(session);
  return it == sessions_.end() ? 0 : it->second.size();
}

std::optional<proto::Frame> WatchHub::last_frame(std::int64_t session) {
  std::lock_guard lock(mutex_);
  const auto it = last_frames_.find(session);
  if (it == last_frames_.end()) return std::nullopt;
  return it->second;
}

}  // namespace flocke::server
