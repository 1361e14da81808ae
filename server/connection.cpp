// The connection's read loop, request scheduling and write queue.
#include "server/connection.h"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <cerrno>

#include <boost/beast/core/stream_traits.hpp>

#include "proto/framing.h"
#include "proto/wire_error.h"
#include "server/log_text.h"

namespace flocke::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {
// A frame's body is read in pieces of at least this, each at most what has arrived so far:
// the buffer is never more than about twice what the client has sent.
constexpr std::size_t kBodyPieceBytes = 64 * 1024;
// How long a connection closing after its last answer takes in what the peer still sends.
constexpr auto kLingerTime = std::chrono::seconds(1);
// The most a connection closing after an error or a drain waits for its last answers.
constexpr auto kCloseDeadline = std::chrono::seconds(10);
// A frame read or replies queued of this size leave free memory behind worth trimming.
constexpr std::size_t kHeavyBytes = 1 << 20;
}  // namespace

template <class Stream>
Connection<Stream>::Connection(ServerContext& context, asio::thread_pool& storage_threads,
                               Stream stream, std::shared_ptr<ConnectionLimits::Address> place,
                               std::string address, std::string peer)
    : context_(context),
      storage_threads_(storage_threads),
      stream_(std::move(stream)),
      read_timer_(stream_.get_executor()),
      stall_timer_(stream_.get_executor()),
      login_timer_(stream_.get_executor()),
      place_(std::move(place)),
      address_(std::move(address)),
      peer_(std::move(peer)),
      dispatcher_(context),
      hello_deadline_(Clock::now() + context.config.hello_timeout),
      last_write_progress_(Clock::now()) {
  context_.connection_objects.fetch_add(1);
  if (!place_) return;
  context_.metrics.connections.fetch_add(1, std::memory_order_relaxed);
  context_.metrics.connections_total.fetch_add(1, std::memory_order_relaxed);
}

template <class Stream>
Connection<Stream>::~Connection() {
  if (heavy_ && context_.memory_trim) context_.memory_trim->soon();
  if (caller_ && caller_->role == storage::Role::kRobot) context_.presence.gone(caller_->name);
  if (place_) {
    context_.metrics.connections.fetch_sub(1, std::memory_order_relaxed);
    place_->add_reply_bytes(-accounted_reply_bytes_, reply_budget());
    place_->queued_event_bytes.fetch_sub(accounted_event_bytes_);
    context_.connection_limits.release(place_);
  } else {
    context_.refusals_open.fetch_sub(1);
  }
  context_.connection_objects.fetch_sub(1);  // last: the server's shutdown waits for it
}

template <class Stream>
void Connection<Stream>::start_refused(const std::string& why) {
  fail_and_close(0, Error(ErrorKind::kUnavailable, why));
}

template <class Stream>
void Connection<Stream>::start() {
  if constexpr (std::is_same_v<Stream, tcp::socket>) {
    read_header();
  } else {
    arm_read_timer(hello_deadline_);
    stream_.async_handshake(asio::ssl::stream_base::server,
                            [self = this->shared_from_this()](const boost::system::error_code& ec) {
                              if (ec) {
                                spdlog::info("{}: TLS handshake failed: {}", self->peer_,
                                             ec.message());
                                self->shut();
                                return;
                              }
                              self->read_header();
                            });
  }
}

template <class Stream>
void Connection<Stream>::arm_read_timer(Clock::time_point deadline) {
  // Before Hello the whole Hello must also come within hello_timeout of connecting.
  read_timer_.expires_at(caller_ ? deadline : std::min(deadline, hello_deadline_));
  read_timer_.async_wait([weak = this->weak_from_this()](const boost::system::error_code& ec) {
    auto self = weak.lock();
    if (ec || !self || self->closed_) return;
    if (self->read_timer_.expiry() > Clock::now()) return;  // re-armed
    const char* why = !self->caller_        ? "no Hello in time"
                      : self->reading_body_ ? "a frame took too long to arrive"
                                            : "idle too long";
    spdlog::info("{}: closed: {}", self->peer_, why);
    self->shut();
  });
}

template <class Stream>
void Connection<Stream>::read_header() {
  reading_ = true;
  arm_read_timer(Clock::now() + context_.config.idle_timeout);
  asio::async_read(
      stream_, asio::buffer(header_),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t) {
        if (ec) {
          self->reading_ = false;
          if (self->draining_) {
            self->maybe_continue();  // drain shut our side: answer, then close
          } else {
            self->shut();  // the peer left
          }
          return;
        }
        const std::uint32_t length = framing::decode_header(
            std::span<const std::uint8_t, framing::kHeaderBytes>(self->header_));
        const ServerConfig& c = self->context_.config;
        // Before Hello nobody is known: only a frame a Hello fits in is read (validate()
        // keeps it under max_frame_bytes).
        const std::uint32_t cap = self->caller_ ? c.max_frame_bytes : c.max_hello_frame_bytes;
        if (length > cap) {
          self->context_.metrics.bad_frames.fetch_add(1, std::memory_order_relaxed);
          const std::string what =
              "a frame of " + std::to_string(length) + " bytes is over this server's cap of " +
              std::to_string(cap) +
              (self->caller_ ? std::string() : " before Hello: the first frame must be a Hello");
          self->fail_and_close(0, Error(ErrorKind::kTooLarge, what));
          return;
        }
        self->read_body(length);
      });
}

template <class Stream>
void Connection<Stream>::read_body(std::uint32_t length) {
  body_length_ = length;
  body_.clear();
  reading_body_ = true;
  arm_read_timer(Clock::now() + context_.config.request_timeout);
  if (length == 0) {
    on_envelope();
    return;
  }
  read_body_piece();
}

template <class Stream>
void Connection<Stream>::read_body_piece() {
  const std::size_t have = body_.size();
  const std::size_t piece =
      std::min<std::size_t>(body_length_ - have, std::max(kBodyPieceBytes, have));
  body_.resize(have + piece);
  asio::async_read(
      stream_, asio::buffer(body_.data() + have, piece),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t) {
        if (ec) {
          self->shut();
          return;
        }
        if (self->body_.size() < self->body_length_) {
          self->read_body_piece();
        } else {
          self->on_envelope();
        }
      });
}

template <class Stream>
void Connection<Stream>::on_envelope() {
  reading_ = false;
  reading_body_ = false;
  read_timer_.cancel();
  proto::Envelope envelope;
  const bool parsed = !body_.empty() && envelope.ParseFromString(body_);
  const std::size_t frame_bytes = body_.size();
  heavy_ = heavy_ || frame_bytes >= kHeavyBytes;
  // A large frame's buffer goes back now, not when a larger one comes.
  if (body_.capacity() > kBodyPieceBytes) {
    std::string().swap(body_);
  } else {
    body_.clear();
  }
  if (!parsed) {
    context_.metrics.bad_frames.fetch_add(1, std::memory_order_relaxed);
    fail_and_close(0, Error(ErrorKind::kProtocol, "a frame that is not a flocke Envelope"));
    return;
  }
  if (!envelope.has_request()) {
    fail_and_close(envelope.request_id(),
                   Error(ErrorKind::kProtocol, "a client sends requests, nothing else"));
    return;
  }
  const std::uint64_t id = envelope.request_id();
  proto::Request request = std::move(*envelope.mutable_request());
  if (caller_ && request.kind_case() == proto::Request::kAppendFrames) {
    append_frames(id, std::move(request), frame_bytes);
    return;
  }
  handle_request(id, std::move(request));
}

template <class Stream>
void Connection<Stream>::handle_request(std::uint64_t id, proto::Request request) {
  using R = proto::Request;
  if (!caller_) {
    if (request.kind_case() != R::kHello) {
      fail_and_close(
          id, Error(ErrorKind::kUnauthenticated, "the first request must be Hello with a token"));
      return;
    }
    busy_ = true;  // nothing more is read until the Hello is answered
    const auto wait = context_.logins.admit(address_, Clock::now());
    if (!wait) {
      context_.metrics.connections_refused.fetch_add(1, std::memory_order_relaxed);
      busy_ = false;
      fail_and_close(id, Error(ErrorKind::kUnavailable,
                               "Hellos from " + address_ +
                                   " wait their turn after wrong tokens, and the queue is full; "
                                   "try again in a few seconds"));
      return;
    }
    if (*wait > Clock::duration::zero()) {
      context_.metrics.logins_delayed.fetch_add(1, std::memory_order_relaxed);
      login_timer_.expires_after(*wait);
      login_timer_.async_wait(
          [self = this->shared_from_this(), id, hello = std::move(*request.mutable_hello())](
              const boost::system::error_code& ec) mutable {
            if (!ec && !self->closed_) self->check_hello(id, std::move(hello));
          });
      return;
    }
    check_hello(id, std::move(*request.mutable_hello()));
    return;
  }
  switch (request.kind_case()) {
    case R::kHello: answer_error(id, Error(ErrorKind::kProtocol, "Hello comes once, first")); break;
    case R::kPing: {
      proto::Envelope pong;
      pong.set_request_id(id);
      pong.mutable_response()->mutable_pong();
      send(pong);
      break;
    }
    default:
      if (inflight_batches_ > 0) {
        parked_.emplace(id, std::move(request));  // after the batches before it are stored
        return;
      }
      run_on_storage(id, std::move(request));
      return;
  }
  maybe_continue();
}

template <class Stream>
void Connection<Stream>::check_hello(std::uint64_t id, proto::Hello hello) {
  busy_ = true;
  asio::post(storage_threads_, [self = this->shared_from_this(), id, hello = std::move(hello)] {
    std::optional<Caller> caller;
    std::optional<Error> error;
    try {
      caller = self->dispatcher_.authenticate(hello);
    } catch (const Error& e) {
      error = e;
    } catch (const std::exception& e) {
      error = Error(ErrorKind::kInternal, std::string("inside the server: ") + e.what());
    }
    asio::post(self->stream_.get_executor(), [self, id, caller, error, client = hello.client()] {
      self->on_hello_checked(id, caller, error, client);
    });
  });
}

template <class Stream>
void Connection<Stream>::on_hello_checked(std::uint64_t id, std::optional<Caller> caller,
                                          std::optional<Error> error, const std::string& client) {
  busy_ = false;
  if (closed_) return;
  if (error) {
    const bool refused =
        error->kind() == ErrorKind::kUnauthenticated || error->kind() == ErrorKind::kProtocol;
    if (refused) {
      // A wrong token or version: its address waits longer next time, and the log gets
      // the first few of a minute, then their number.
      context_.metrics.failed_logins.fetch_add(1, std::memory_order_relaxed);
      const auto advice = context_.logins.failed(address_, Clock::now());
      if (advice.left_out > 0) {
        spdlog::info("{} more refused Hellos from {} in the last minute were not logged one by one",
                     advice.left_out, address_);
      }
      if (advice.log_this) spdlog::info("{}: refused: {}", peer_, log_text(error->what()));
    } else {
      spdlog::warn("{}: Hello not checked: {}", peer_, log_text(error->what()));
    }
    fail_and_close(id, *error);
    return;
  }
  context_.logins.succeeded(address_);
  caller_ = caller;
  if (caller_->role == storage::Role::kRobot) context_.presence.connected(caller_->name);
  spdlog::info("{}: {} ({}) connected with {}", peer_, log_text(caller->name),
               storage::role_name(caller->role),
               client.empty() ? std::string("an unnamed client") : log_text(client));
  proto::Envelope reply;
  reply.set_request_id(id);
  auto* hello_reply = reply.mutable_response()->mutable_hello();
  hello_reply->set_protocol_version(proto::PROTOCOL_VERSION);
  hello_reply->set_principal(caller->name);
  hello_reply->set_role(std::string(storage::role_name(caller->role)));
  hello_reply->set_server("flocke-server " FLOCKE_VERSION);
  hello_reply->set_max_frame_bytes(context_.config.max_frame_bytes);
  hello_reply->set_heartbeat_s(static_cast<std::uint32_t>(
      std::max<std::int64_t>(1, context_.config.heartbeat.count() / 1000)));
  send(reply);
  maybe_continue();
}

template <class Stream>
void Connection<Stream>::run_on_storage(std::uint64_t id, proto::Request request) {
  busy_ = true;
  const auto kind = request.kind_case();
  // A watch's events wait until its answer is on the wire, so the answer comes first.
  if (kind == proto::Request::kWatchJob || kind == proto::Request::kWatchSession) held_events_[id];
  asio::post(storage_threads_, [self = this->shared_from_this(), id, kind, caller = *caller_,
                                request = std::move(request)]() mutable {
    // Checked when the work would start, so however many connections an address opens,
    // its unread replies stay near the bound (plus what the storage threads are making).
    if (self->place_ && self->place_->queued_reply_bytes() > self->reply_budget()) {
      asio::post(self->stream_.get_executor(), [self, id, request = std::move(request)]() mutable {
        self->wait_for_address(id, std::move(request));
      });
      return;
    }
    std::optional<proto::Response> response;
    std::optional<Error> error;
    try {
      const RequestOrigin origin{id, self->weak_from_this()};
      response = self->dispatcher_.handle(caller, request, origin);
    } catch (const Error& e) {
      error = e;
    } catch (const std::bad_alloc&) {
      error = Error(ErrorKind::kTooLarge, "the request needs more memory than the server has");
    } catch (const std::exception& e) {
      spdlog::error("{}: request failed inside the server: {}", self->peer_, log_text(e.what()));
      error = Error(ErrorKind::kInternal, std::string("inside the server: ") + e.what());
    }
    asio::post(self->stream_.get_executor(), [self, id, kind, response = std::move(response),
                                              error = std::move(error)]() mutable {
      self->busy_ = false;
      self->request_waited_ = false;
      self->context_.metrics.requests.fetch_add(1, std::memory_order_relaxed);
      if (error) {
        self->answer_error(id, *error);
      } else {
        // Frames may go only to the sessions this connection started or resumed.
        if (response->has_session_started())
          self->sessions_.insert(response->session_started().session().id());
        if (kind == proto::Request::kResumeSession)
          self->sessions_.insert(response->session().id());
        proto::Envelope reply;
        reply.set_request_id(id);
        *reply.mutable_response() = std::move(*response);
        // What making a large answer took on the storage thread is free now: hand it back.
        if (self->send(reply) >= kHeavyBytes && self->context_.memory_trim)
          self->context_.memory_trim->soon();
      }
      if (const auto held = self->held_events_.find(id); held != self->held_events_.end()) {
        std::vector<HeldEvent> events = std::move(held->second);
        self->held_events_.erase(held);
        if (!error) {
          for (const auto& e : events) self->send_event(id, e.event, e.droppable);
        }
      }
      self->maybe_continue();
    });
  });
}

template <class Stream>
void Connection<Stream>::wait_for_address(std::uint64_t id, proto::Request request) {
  if (closed_) return;
  if (!request_waited_) context_.metrics.requests_delayed.fetch_add(1, std::memory_order_relaxed);
  request_waited_ = true;
  waiting_request_.emplace(id, std::move(request));
  // Woken when the address's replies go under the budget (by whichever connection sends
  // or closes), not by polling.
  const bool waits = place_->wait_for_room(reply_budget(), [weak = this->weak_from_this()] {
    if (auto self = weak.lock())
      asio::post(self->stream_.get_executor(), [self] { self->resume_waiting(); });
  });
  if (!waits) resume_waiting();
}

template <class Stream>
void Connection<Stream>::resume_waiting() {
  if (closed_ || !waiting_request_) return;
  // Nothing was read while the request waited, so a peer that left is only seen by looking;
  // its answer would be work for nobody.
  char byte;
  const ssize_t peeked = ::recv(boost::beast::get_lowest_layer(stream_).native_handle(), &byte, 1,
                                MSG_PEEK | MSG_DONTWAIT);
  if (peeked == 0 || (peeked < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
    shut();  // closed or reset
    return;
  }
  auto [id, request] = std::move(*waiting_request_);
  waiting_request_.reset();
  run_on_storage(id, std::move(request));
}

template <class Stream>
std::int64_t Connection<Stream>::reply_budget() const {
  return static_cast<std::int64_t>(context_.config.reply_queue_bytes_per_address);
}

template <class Stream>
bool Connection<Stream>::behind() const {
  // Its own queue, or what all connections of its address hold of events.
  return queued_bytes_.load(std::memory_order_relaxed) > context_.config.viewer_queue_bytes ||
         (place_ && place_->queued_event_bytes.load(std::memory_order_relaxed) >
                        static_cast<std::int64_t>(context_.config.viewer_queue_bytes_per_address));
}

template <class Stream>
void Connection<Stream>::account_replies() {
  queued_bytes_.store(writes_.held_bytes(), std::memory_order_relaxed);
  heavy_ = heavy_ || writes_.held_bytes() >= kHeavyBytes;
  if (heavy_ && writes_.empty() && inflight_batches_ == 0 && !busy_) {
    heavy_ = false;
    if (context_.memory_trim) context_.memory_trim->soon();
  }
  if (!place_) return;
  const auto owned = static_cast<std::int64_t>(writes_.held_owned_bytes());
  const auto events = static_cast<std::int64_t>(writes_.held_bytes()) - owned;
  place_->add_reply_bytes(owned - accounted_reply_bytes_, reply_budget());
  place_->queued_event_bytes.fetch_add(events - accounted_event_bytes_);
  accounted_reply_bytes_ = owned;
  accounted_event_bytes_ = events;
}

template <class Stream>
void Connection<Stream>::append_frames(std::uint64_t id, proto::Request request,
                                       std::size_t frame_bytes) {
  auto& r = *request.mutable_append_frames();
  const std::int64_t session = r.session_id();
  if (caller_->role == storage::Role::kRobot) context_.presence.seen(caller_->name);
  if (!sessions_.count(session)) {
    answer_error(id, Error(ErrorKind::kPermissionDenied,
                           "session " + std::to_string(session) +
                               " was not started or resumed on this connection"));
    maybe_continue();
    return;
  }
  ++inflight_batches_;
  inflight_batch_bytes_ += frame_bytes;
  const auto received = Clock::now();
  auto batch = std::make_shared<proto::FrameBatch>(std::move(*r.mutable_batch()));
  const std::uint64_t first = batch->first_sequence();
  const auto count = static_cast<std::uint32_t>(batch->frames_size());
  context_.ingest.submit(
      session, batch,
      [self = this->shared_from_this(), id, session, first, count, received, frame_bytes](
          bool stored, const std::optional<Error>& error) {
        asio::post(self->stream_.get_executor(),
                   [self, id, session, first, count, received, stored, error, frame_bytes] {
                     --self->inflight_batches_;
                     self->inflight_batch_bytes_ -= frame_bytes;
                     if (error) {
                       self->answer_error(id, *error);
                     } else {
                       proto::Envelope ack;
                       ack.set_request_id(id);
                       auto* a = ack.mutable_response()->mutable_frames_ack();
                       a->set_session_id(session);
                       a->set_first_sequence(first);
                       a->set_frame_count(count);
                       a->set_stored(stored);
                       self->send(ack);
                       self->context_.metrics.observe_ack_latency(
                           std::chrono::duration<double>(Clock::now() - received).count());
                     }
                     self->maybe_continue();
                   });
      });
  maybe_continue();
}

template <class Stream>
void Connection<Stream>::maybe_continue() {
  if (closed_) return;
  if (parked_ && inflight_batches_ == 0 && !busy_) {
    auto [id, request] = std::move(*parked_);
    parked_.reset();
    run_on_storage(id, std::move(request));
    return;
  }
  if (draining_ || close_after_write_) {
    if (!busy_ && inflight_batches_ == 0 && !parked_) {
      if (!close_after_write_) {
        close_after_write_ = true;
        arm_close_deadline();
      }
      if (!writing_ && writes_.empty()) finish_close();
    }
    return;
  }
  const ServerConfig& c = context_.config;
  if (reading_ || busy_ || parked_ || inflight_batches_ >= c.frame_window ||
      inflight_batch_bytes_ >= c.frame_window_bytes)
    return;
  // Replies the client does not take: its next request waits in TCP, not in our memory.
  // (Events have their own bound: past viewer_queue_bytes they are skipped.)
  if (writes_.held_owned_bytes() > c.reply_queue_bytes) return;
  read_header();
}

template <class Stream>
void Connection<Stream>::watch_for_stall() {
  if (stall_watched_ || closed_) return;
  stall_watched_ = true;
  stall_timer_.expires_at(last_write_progress_ + context_.config.write_stall_timeout);
  stall_timer_.async_wait([weak = this->weak_from_this()](const boost::system::error_code& ec) {
    auto self = weak.lock();
    if (!self) return;
    self->stall_watched_ = false;
    if (ec || self->closed_ || !self->writing_) return;  // nothing waits to be taken
    if (Clock::now() - self->last_write_progress_ < self->context_.config.write_stall_timeout) {
      self->watch_for_stall();  // it took some since: wait the rest
      return;
    }
    self->context_.metrics.connections_closed_unread.fetch_add(1, std::memory_order_relaxed);
    spdlog::info(
        "{}: closed: {} bytes waiting, none taken for {} s", self->peer_,
        self->writes_.held_bytes(),
        std::chrono::duration_cast<std::chrono::seconds>(self->context_.config.write_stall_timeout)
            .count());
    self->shut();
  });
}

template <class Stream>
void Connection<Stream>::shut_after(Clock::duration delay) {
  // On the read timer, which nothing else needs once the connection is on its way out.
  read_timer_.expires_after(delay);
  read_timer_.async_wait([weak = this->weak_from_this()](const boost::system::error_code& ec) {
    auto self = weak.lock();
    if (self && ec != asio::error::operation_aborted) self->shut();
  });
}

template <class Stream>
void Connection<Stream>::arm_close_deadline() {
  // A connection on its way out gets this long to take its last answers, whatever it does.
  shut_after(std::min<Clock::duration>(kCloseDeadline, context_.config.write_stall_timeout));
}

template <class Stream>
void Connection<Stream>::answer_error(std::uint64_t id, const Error& error) {
  context_.metrics.request_errors.fetch_add(1, std::memory_order_relaxed);
  proto::Envelope reply;
  reply.set_request_id(id);
  reply.mutable_error()->set_code(wire_error_code(error.kind()));
  reply.mutable_error()->set_message(error.what());
  send(reply);
}

template <class Stream>
void Connection<Stream>::fail_and_close(std::uint64_t id, const Error& error) {
  answer_error(id, error);
  close_after_write_ = true;
  reading_ = false;
  arm_close_deadline();
  write_next();
}

template <class Stream>
std::size_t Connection<Stream>::send(const proto::Envelope& envelope) {
  if (closed_) return 0;
  std::string bytes;
  try {
    framing::append_record(envelope, bytes, context_.config.max_frame_bytes);
  } catch (const Error& e) {
    if (envelope.has_error()) return 0;  // cannot happen: an error is small
    answer_error(envelope.request_id(), e);
    return 0;
  }
  const std::size_t size = bytes.size();
  writes_.append(std::move(bytes));
  account_replies();
  write_next();
  return size;
}

template <class Stream>
void Connection<Stream>::count_skipped(const SharedEvent& event) {
  skipped_frames_.fetch_add(event.frames, std::memory_order_relaxed);
  context_.metrics.events_skipped.fetch_add(1, std::memory_order_relaxed);
}

template <class Stream>
void Connection<Stream>::send_event(std::uint64_t request_id,
                                    const std::shared_ptr<const SharedEvent>& event,
                                    bool droppable) {
  if (closed_) return;
  if (droppable && behind()) {
    count_skipped(*event);
    return;
  }
  if (event->frames > 0 || event->ends_watch) {
    if (const std::uint64_t missed = skipped_frames_.exchange(0); missed > 0) {
      proto::Envelope note;
      note.set_request_id(request_id);
      note.mutable_event()->set_skipped_frames(missed);
      send(note);
    }
  }
  // [length][Envelope{request_id}][the shared Envelope{event}]: one Envelope on the wire.
  proto::Envelope head;
  head.set_request_id(request_id);
  std::string prefix(framing::kHeaderBytes, '\0');
  head.AppendToString(&prefix);
  const std::size_t length = prefix.size() - framing::kHeaderBytes + event->envelope_bytes.size();
  if (length > context_.config.max_frame_bytes) return;  // cannot happen: its batch was smaller
  const auto header = framing::encode_header(static_cast<std::uint32_t>(length));
  std::copy(header.begin(), header.end(), prefix.begin());
  writes_.append(std::string_view(prefix));
  writes_.append_shared(std::shared_ptr<const std::string>(event, &event->envelope_bytes));
  account_replies();
  write_next();
}

template <class Stream>
void Connection<Stream>::write_next() {
  if (writing_ || closed_) return;
  if (writes_.empty()) {
    if (close_after_write_) finish_close();
    return;
  }
  writing_ = true;
  last_write_progress_ = Clock::now();
  watch_for_stall();  // a write the peer never takes closes the connection
  stream_.async_write_some(
      writes_.begin_write(),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t written) {
        self->writing_ = false;
        if (written > 0) self->last_write_progress_ = Clock::now();
        self->writes_.end_write(written);
        self->account_replies();
        if (ec) {
          self->shut();
          return;
        }
        self->write_next();
        self->maybe_continue();  // under reply_queue_bytes again: read on
      });
}

template <class Stream>
void Connection<Stream>::deliver(std::uint64_t request_id, std::shared_ptr<const SharedEvent> event,
                                 bool droppable) {
  // A watcher that is behind costs the publisher a counter, nothing queued or copied.
  if (droppable && behind()) {
    count_skipped(*event);
    return;
  }
  asio::post(stream_.get_executor(), [self = this->shared_from_this(), request_id,
                                      event = std::move(event), droppable] {
    if (const auto held = self->held_events_.find(request_id); held != self->held_events_.end()) {
      held->second.push_back(HeldEvent{event, droppable});
      return;
    }
    self->send_event(request_id, event, droppable);
  });
}

template <class Stream>
void Connection<Stream>::drain() {
  asio::post(stream_.get_executor(), [self = this->shared_from_this()] {
    self->draining_ = true;
    if (self->reading_) {
      // Ends the pending read (as end of stream) but keeps the write side for answers.
      boost::system::error_code ec;
      boost::beast::get_lowest_layer(self->stream_).shutdown(tcp::socket::shutdown_receive, ec);
    }
    self->maybe_continue();
  });
}

template <class Stream>
void Connection<Stream>::close() {
  asio::post(stream_.get_executor(), [self = this->shared_from_this()] { self->shut(); });
}

template <class Stream>
void Connection<Stream>::finish_close() {
  if (closed_ || lingering_) return;
  // The last answer is out: close our side, and take in what the peer still sends for a
  // moment, so a client that sent more behind a refused frame gets the answer instead of a
  // reset (closing with unread bytes would send one, and the peer would drop the answer).
  lingering_ = true;
  boost::system::error_code ec;
  boost::beast::get_lowest_layer(stream_).shutdown(tcp::socket::shutdown_send, ec);
  shut_after(kLingerTime);
  body_.resize(4096);
  discard_input();
}

template <class Stream>
void Connection<Stream>::discard_input() {
  boost::beast::get_lowest_layer(stream_).async_read_some(
      asio::buffer(body_),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t) {
        if (ec) {
          self->shut();
          return;
        }
        self->discard_input();
      });
}

template <class Stream>
void Connection<Stream>::shut() {
  if (closed_) return;
  closed_ = true;
  reading_ = false;
  read_timer_.cancel();
  stall_timer_.cancel();
  login_timer_.cancel();
  boost::system::error_code ec;
  auto& socket = boost::beast::get_lowest_layer(stream_);
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
}

template class Connection<tcp::socket>;
template class Connection<asio::ssl::stream<tcp::socket>>;

}  // namespace flocke::server
