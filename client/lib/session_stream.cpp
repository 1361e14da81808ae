// The session's sender thread: it spools each batch (client/lib/session_spool.h has the
// folder's format), streams it in a window, reconnects and resends, pushes and ends.
#include "client/lib/session_stream.h"

#include <condition_variable>
#include <deque>
#include <future>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "client/lib/registry.h"
#include "client/lib/session_spool.h"

namespace flocke::client {
namespace {

constexpr auto kAckPoll = std::chrono::milliseconds(20);

// A robot event from the server: a stop request, or how many watch the session.
void hear(SessionStream::ServerSays& says, const proto::Event& event) {
  if (event.has_stop()) says.stop_requested = true;
  if (event.has_watchers()) says.watched = event.watchers().count() > 0;
}

}  // namespace

struct SessionStream::Sender {
  struct Item {
    std::shared_ptr<const proto::FrameBatch> batch;
    bool sent_before = false;
  };
  struct End {
    proto::BrainState state;
    std::string summary_json;
    bool aborted = false;
    bool push = true;  // false: abandoned, no brain to push (the robot lost it)
  };

  Sender(const SessionOptions& o, SessionSpool spool_,
         std::shared_ptr<SessionStream::ServerSays> says)
      : options(o),
        id(spool_.meta().session_id),
        start_version(spool_.meta().start_version),
        parent(start_version),
        robot(spool_.meta().robot),
        spool(std::move(spool_)),
        server_says(std::move(says)) {}

  ~Sender() {
    {
      std::lock_guard lock(mutex);
      stopping = true;
    }
    wake.notify_all();
    if (thread.joinable()) thread.join();
    if (server) server->connection().on_robot_event(nullptr);  // a shared link lives on
  }

  // The server's events for this session (a stop, the watchers) on `link`.
  void listen(Registry& link) {
    link.connection().on_robot_event(
        [says = server_says](const proto::Event& e) { hear(*says, e); });
  }

  void run() {
    thread = std::thread([this] { loop(); });
  }

  void loop() {
    auto backoff = options.connect.backoff_initial;
    bool connected_once = server.has_value();
    for (;;) {
      std::deque<std::shared_ptr<const proto::FrameBatch>> fresh;
      {
        std::unique_lock lock(mutex);
        if (stopping) return;
        fresh.swap(incoming);
      }
      try {
        for (auto& batch : fresh) spool_batch(*batch);
      } catch (const Error& e) {
        record_error(e);  // the disk is full or gone: keep streaming what we have
      }
      for (auto& batch : fresh) unacked.push_back(Item{batch, false});
      if (refused) {
        idle_wait();  // the server refused this session for good: finish() reports it
        continue;
      }

      if (!server || !server->connection().alive()) {
        inflight.clear();
        server.reset();
        set_link(false);
        if (unacked.empty() && !end_pending() && !autosave_pending()) {
          idle_wait();
          continue;
        }
        if (!reconnect()) {
          std::unique_lock lock(mutex);
          wake.wait_for(lock, backoff, [&] { return stopping; });
          backoff = std::min(options.connect.backoff_max, backoff * 2);
          continue;
        }
        backoff = options.connect.backoff_initial;
        if (connected_once) {
          std::lock_guard lock(mutex);
          ++stats.reconnects;
        }
        connected_once = true;
      }

      while (static_cast<int>(inflight.size()) < options.window &&
             inflight.size() < unacked.size()) {
        Item& item = unacked[inflight.size()];
        if (item.sent_before) {
          std::lock_guard lock(mutex);
          ++stats.batches_resent;
        }
        item.sent_before = true;
        inflight.push_back(server->send_frames(id, *item.batch));
      }

      if (!inflight.empty()) {
        if (inflight.front().wait_for(kAckPoll) != std::future_status::ready) continue;
        try {
          inflight.front().get();
          acknowledge_front();
        } catch (const Error& e) {
          if (may_succeed_later(e.kind()) || e.kind() == ErrorKind::kIo) {
            // The link is gone, or the server could not write (a full disk): keep the
            // batch, reconnect after a pause and resend from the front.
            if (e.kind() == ErrorKind::kIo) {
              record_error(e);
              std::unique_lock lock(mutex);
              wake.wait_for(lock, options.connect.backoff_max, [&] { return stopping; });
            }
            server.reset();
            continue;
          }
          record_error(e);  // refused for good (not live, other content): never storable
          acknowledge_front();
        }
        continue;
      }
      if (autosave_pending()) {
        send_autosave();
        continue;
      }
      if (end_pending()) {
        send_end();
        continue;
      }
      idle_wait();
    }
  }

  bool end_pending() {
    std::lock_guard lock(mutex);
    return end.has_value() && !result && unacked.empty() && incoming.empty();
  }

  bool autosave_pending() {
    std::lock_guard lock(mutex);
    return autosave.has_value();
  }

  void idle_wait() {
    std::unique_lock lock(mutex);
    wake.wait_for(lock, std::chrono::milliseconds(50), [&] {
      return stopping || !incoming.empty() || autosave.has_value() || (end && !result);
    });
  }

  // A push of the brain as it stands, on the last version pushed; the session goes on.
  proto::Pushed push_state(const proto::BrainState& state, const std::string& message) {
    Push p(options.brain, state, parent);
    p.message = message;
    p.session_id = id;
    if (options.push_branch.empty())
      p.branch_on_conflict = conflict_branch();
    else
      p.branch = options.push_branch;
    proto::Pushed pushed = server->push(p);
    if (pushed.version().id() != parent) {
      parent = pushed.version().id();
      try {
        spool.set_pushed(parent);
      } catch (const Error& e) {
        record_error(e);  // only recover() after a restart needs it; the push landed
      }
    }
    std::lock_guard lock(mutex);
    stats.last_push_ref = pushed.ref();
    return pushed;
  }

  std::string conflict_branch() const {
    return (robot.empty() ? std::string("session") : robot) + "/" + std::to_string(id);
  }

  void send_autosave() {
    std::optional<std::pair<proto::BrainState, std::string>> save;
    {
      std::lock_guard lock(mutex);
      save.swap(autosave);
    }
    try {
      settle_in_doubt();
      push_state(save->first, save->second);
      std::lock_guard lock(mutex);
      ++stats.autosaves;
    } catch (const Error& err) {
      if (may_succeed_later(err.kind())) {
        // It may have landed: pushed again before anything else, so the next push grows
        // from it instead of losing to it (the same push again is acknowledged again).
        if (!in_doubt) in_doubt = std::move(save);
        server.reset();
        return;
      }
      record_error(err);  // refused: the end's push still carries everything
    }
  }

  // An autosave whose answer the link lost, settled first.
  void settle_in_doubt() {
    if (!in_doubt) return;
    push_state(in_doubt->first, in_doubt->second);
    in_doubt.reset();
    std::lock_guard lock(mutex);
    ++stats.autosaves;
  }

  bool reconnect() {
    std::optional<Registry> fresh;
    try {
      ConnectOptions once = options.connect;
      once.attempts = 1;
      fresh.emplace(Registry::connect(once));
      listen(*fresh);
      fresh->resume_session(id);
      server = std::move(fresh);
      set_link(true);
      return true;
    } catch (const Error& e) {
      if (may_succeed_later(e.kind())) return false;
      if (e.kind() != ErrorKind::kIo && fresh && ended_before(*fresh)) return false;
      record_error(e);
      // Refused for good (the session ended, its brain deleted, the token revoked):
      // waiting for the link to come back would never end.
      if (e.kind() != ErrorKind::kIo) {
        std::lock_guard lock(mutex);
        refused = true;
        end_error =
            Error(e.kind(), "session " + std::to_string(id) + " cannot be resumed: " + e.what());
        result = SessionEnd{};
        wake.notify_all();
      }
      return false;
    }
  }

  // A spooled end the server already has (the robot died after the server ended the
  // session and before the spool was removed): the session is done, and so is the spool.
  // Only an end with a push: an abandoned session ended by somebody else is not ours, and
  // neither is an end that names no version (an admin's).
  bool ended_before(Registry& r) {
    std::optional<End> spooled;
    {
      std::lock_guard lock(mutex);
      spooled = end;
    }
    if (!spooled || !spooled->push) return false;
    try {
      const proto::Session session = r.session(id);
      if (session.status() != (spooled->aborted ? "aborted" : "ended") ||
          session.end_version().empty())
        return false;
      spool.remove();
      std::lock_guard lock(mutex);
      refused = true;  // nothing more to send
      result = SessionEnd{session.end_version(), "", session.frame_count()};
      wake.notify_all();
      return true;
    } catch (const Error&) {
      return false;
    }
  }

  void set_link(bool up) {
    std::lock_guard lock(mutex);
    stats.link_up = up;
  }

  void spool_batch(const proto::FrameBatch& batch) {
    spool.append(batch);
    std::lock_guard lock(mutex);
    ++stats.batches_spooled;
    stats.frames_spooled += static_cast<std::uint64_t>(batch.frames_size());
  }

  void acknowledge_front() {
    const auto& batch = *unacked.front().batch;
    const std::uint64_t next =
        batch.first_sequence() + static_cast<std::uint64_t>(batch.frames_size());
    unacked.pop_front();
    inflight.pop_front();
    {
      std::lock_guard lock(mutex);
      ++stats.batches_acked;
    }
    try {
      spool.set_acked(next);  // a hint for recover(); a lost one only means a resend
    } catch (const Error&) {
    }
    wake.notify_all();
  }

  void send_end() {
    End e;
    {
      std::lock_guard lock(mutex);
      e = *end;
    }
    try {
      // Pushed once: a lost answer to EndSession must not push again on our own version.
      if (e.push && !end_pushed) {
        settle_in_doubt();
        end_pushed = push_state(e.state, "session " + std::to_string(id));
      }
      const proto::Pushed pushed = end_pushed.value_or(proto::Pushed());

      EndSession finish(id);
      finish.aborted = e.aborted;
      finish.end_version = pushed.version().id();
      finish.summary_json = e.summary_json;
      proto::Session session;
      try {
        session = server->end_session(finish);
      } catch (const Error& err) {
        // Our earlier EndSession landed but its answer was lost: the session has ended.
        if (err.kind() != ErrorKind::kInvalidArgument) throw;
        session = server->session(id);
        // Ended by us, with what we pushed; anything else (aborted by someone else) is
        // not this robot's end and is said so.
        if (session.status() != (e.aborted ? "aborted" : "ended") ||
            session.end_version() != pushed.version().id())
          throw;
      }
      SessionEnd done{pushed.version().id(), pushed.ref(), session.frame_count()};
      spool.remove();  // the server has it all
      std::lock_guard lock(mutex);
      result = done;
      wake.notify_all();
    } catch (const Error& err) {
      if (may_succeed_later(err.kind())) {
        server.reset();
        return;
      }
      std::lock_guard lock(mutex);
      end_error = err;
      result = SessionEnd{};
      wake.notify_all();
    }
  }

  void record_error(const Error& e) {
    std::lock_guard lock(mutex);
    last_error = e;
    stats.last_error = e.what();
  }

  SessionOptions options;
  std::int64_t id;
  std::string start_version;
  std::string parent;  // the version the next push grows from
  std::string robot;   // the session's robot: its conflict branch is <robot>/<id>
  SessionSpool spool;
  // Shared with the link's handler, which may outlive this sender on a shared link.
  std::shared_ptr<SessionStream::ServerSays> server_says;
  std::optional<Registry> server;  // the link, while it is up

  std::mutex mutex;
  std::condition_variable wake;
  std::deque<std::shared_ptr<const proto::FrameBatch>> incoming;
  bool stopping = false;
  std::optional<End> end;
  std::optional<std::pair<proto::BrainState, std::string>> autosave;  // state, message
  bool refused = false;  // the server refused to resume the session: nothing more to send
  std::optional<SessionEnd> result;
  std::optional<Error> end_error;
  std::optional<Error> last_error;
  SessionStats stats;

  // Sender thread only.
  std::optional<std::pair<proto::BrainState, std::string>> in_doubt;  // sent, answer lost
  std::optional<proto::Pushed> end_pushed;
  std::deque<Item> unacked;
  std::deque<std::future<proto::Response>> inflight;  // for the first inflight.size() of unacked
  std::thread thread;
};

SessionStream::SessionStream(const SessionOptions& options, SessionSpool spool)
    : options_(options),
      id_(spool.meta().session_id),
      start_version_(spool.meta().start_version),
      folder_(spool.folder()) {
  if (options_.frames_per_batch < 1 || options_.frames_per_batch > 10000)
    throw Error(ErrorKind::kInvalidArgument, "frames_per_batch must be 1-10000");
  if (options_.window < 1)
    throw Error(ErrorKind::kInvalidArgument, "the window must be at least 1");
  sender_ = std::make_unique<Sender>(options_, std::move(spool), server_says_);
}

SessionStream::~SessionStream() = default;

std::unique_ptr<SessionStream> SessionStream::start(const SessionOptions& options,
                                                    proto::BrainState* start_state,
                                                    const std::string& start_spec,
                                                    std::optional<Registry> link) {
  if (options.spool_dir.empty())
    throw Error(ErrorKind::kInvalidArgument, "a session needs a spool folder");
  std::filesystem::create_directories(options.spool_dir);
  Registry server = link ? std::move(*link) : Registry::connect(options.connect);
  NewSession request(options.brain);
  request.kind = options.kind;
  request.spec = start_spec;
  request.with_state = start_state != nullptr && !options.fresh;
  request.fresh = options.fresh;
  const proto::SessionStarted started = server.start_session(request);
  if (start_state) *start_state = started.state();
  SessionSpool::Meta meta;
  meta.brain = options.brain;
  meta.session_id = started.session().id();
  meta.start_version = started.session().start_version();
  meta.robot = started.session().robot();
  meta.push_branch = options.push_branch;
  meta.server = options.connect.server;
  std::unique_ptr<SessionStream> stream(
      new SessionStream(options, SessionSpool::create(options.spool_dir, meta, *options.env)));
  stream->sender_->listen(server);
  stream->sender_->server = std::move(server);
  stream->sender_->set_link(true);
  stream->sender_->run();
  return stream;
}

std::vector<std::filesystem::path> SessionStream::unfinished(
    const std::filesystem::path& spool_dir) {
  return SessionSpool::unfinished(spool_dir);
}

std::unique_ptr<SessionStream> SessionStream::recover(const SessionOptions& options,
                                                      const std::filesystem::path& session_dir) {
  SessionSpool spool = SessionSpool::open(session_dir, *options.env);
  const SessionSpool::Meta meta = spool.meta();
  if (!meta.server.empty() && meta.server != options.connect.server) {
    throw Error(ErrorKind::kConflict, session_dir.string() + " is a session of the server at " +
                                          meta.server + ", not " + options.connect.server);
  }
  SessionOptions o = options;
  o.brain = meta.brain;
  o.push_branch = meta.push_branch;
  const std::string pushed = spool.pushed();
  const std::uint64_t acked = spool.acked();
  SessionSpool::Log log = spool.read_log();
  std::optional<SessionSpool::End> end = spool.read_end();
  std::unique_ptr<SessionStream> stream(new SessionStream(o, std::move(spool)));
  if (!pushed.empty()) stream->sender_->parent = pushed;
  // Every whole batch after the last recorded ack goes again (the server stores a resent
  // batch once); a torn last record was never sent and is dropped.
  for (proto::FrameBatch& batch : log.batches) {
    if (batch.first_sequence() + static_cast<std::uint64_t>(batch.frames_size()) > acked) {
      stream->sender_->unacked.push_back(
          Sender::Item{std::make_shared<proto::FrameBatch>(std::move(batch)), true});
    }
  }
  stream->next_sequence_ = log.next_sequence;
  if (end)
    stream->sender_->end = Sender::End{std::move(end->state), end->summary_json, end->aborted};
  stream->sender_->run();
  return stream;
}

void SessionStream::add(const proto::Frame& frame) {
  if (frame.sequence() != next_sequence_) {
    throw Error(ErrorKind::kInvalidArgument, "frame " + std::to_string(frame.sequence()) +
                                                 " out of order: the session expects " +
                                                 std::to_string(next_sequence_));
  }
  if (pending_.frames_size() == 0) pending_.set_first_sequence(frame.sequence());
  *pending_.add_frames() = frame;
  ++next_sequence_;
  {
    std::lock_guard lock(sender_->mutex);
    ++sender_->stats.frames_added;
  }
  if (pending_.frames_size() >= options_.frames_per_batch) hand_over_pending();
}

void SessionStream::hand_over_pending() {
  if (pending_.frames_size() == 0) return;
  auto batch = std::make_shared<proto::FrameBatch>(std::move(pending_));
  pending_ = proto::FrameBatch();
  std::lock_guard lock(sender_->mutex);
  sender_->incoming.push_back(std::move(batch));
  sender_->wake.notify_all();
}

SessionEnd SessionStream::finish(const proto::BrainState& learned, const std::string& summary_json,
                                 std::chrono::milliseconds deadline, bool aborted) {
  hand_over_pending();
  // The end goes to the spool first, so a restart before the server is back keeps it; a
  // spool that cannot take it (a full disk) does not keep the end from the server.
  const std::string summary = summary_json.empty() ? "{}" : summary_json;
  try {
    sender_->spool.write_end(SessionSpool::End{learned, summary, aborted});
  } catch (const Error& e) {
    sender_->record_error(e);
  }
  {
    std::lock_guard lock(sender_->mutex);
    sender_->end = Sender::End{learned, summary, aborted};
    sender_->wake.notify_all();
  }
  return wait_for_end(deadline);
}

void SessionStream::autosave(const proto::BrainState& state, const std::string& message) {
  std::lock_guard lock(sender_->mutex);
  sender_->autosave.emplace(state, message);  // a newer save replaces one not yet sent
  sender_->wake.notify_all();
}

bool SessionStream::has_spooled_end() const {
  std::lock_guard lock(sender_->mutex);
  return sender_->end.has_value();
}

SessionEnd SessionStream::abandon(const std::string& reason, std::chrono::milliseconds deadline) {
  return end_without_brain(nlohmann::json({{"reason", reason}}).dump(), true, deadline);
}

SessionEnd SessionStream::end_without_brain(const std::string& summary_json, bool aborted,
                                            std::chrono::milliseconds deadline) {
  if (has_spooled_end())
    throw Error(ErrorKind::kInvalidArgument,
                "session " + std::to_string(id_) + " has a spooled end: finish it instead");
  hand_over_pending();
  {
    std::lock_guard lock(sender_->mutex);
    Sender::End end;
    end.summary_json = summary_json.empty() ? "{}" : summary_json;
    end.aborted = aborted;
    end.push = false;
    sender_->end = std::move(end);
    sender_->wake.notify_all();
  }
  return wait_for_end(deadline);
}

SessionEnd SessionStream::finish_spooled(std::chrono::milliseconds deadline) {
  if (!has_spooled_end())
    throw Error(ErrorKind::kInvalidArgument,
                "session " + std::to_string(id_) + " has no spooled end");
  return wait_for_end(deadline);
}

SessionEnd SessionStream::wait_for_end(std::chrono::milliseconds deadline) {
  std::unique_lock lock(sender_->mutex);
  if (!sender_->wake.wait_for(lock, deadline, [&] { return sender_->result.has_value(); })) {
    throw Error(ErrorKind::kUnavailable,
                "session " + std::to_string(id_) + " could not reach the server within " +
                    std::to_string(deadline.count() / 1000) + " s; its frames and brain wait in " +
                    folder_.string() + " (recover() sends them)");
  }
  if (sender_->end_error) throw *sender_->end_error;
  return *sender_->result;
}

SessionStats SessionStream::stats() const {
  std::lock_guard lock(sender_->mutex);
  return sender_->stats;
}

}  // namespace flocke::client
