// The connection's read loop, request scheduling and write queue.
#include "server/connection.h"

#include <spdlog/spdlog.h>

#include <boost/beast/core/stream_traits.hpp>

#include "proto/framing.h"
#include "proto/wire_error.h"

namespace flocke::server {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

template <class Stream>
Connection<Stream>::Connection(ServerContext& context, asio::thread_pool& storage_threads,
                               Stream stream, std::string peer)
    : context_(context),
      storage_threads_(storage_threads),
      stream_(std::move(stream)),
      timer_(stream_.get_executor()),
      peer_(std::move(peer)),
      dispatcher_(context) {
  context_.metrics.connections.fetch_add(1, std::memory_order_relaxed);
  context_.metrics.connections_total.fetch_add(1, std::memory_order_relaxed);
}

template <class Stream>
Connection<Stream>::~Connection() {
  context_.metrics.connections.fetch_sub(1, std::memory_order_relaxed);
}

template <class Stream>
void Connection<Stream>::start() {
  if constexpr (std::is_same_v<Stream, tcp::socket>) {
    read_header();
  } else {
    arm_timer(context_.config.request_timeout);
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
void Connection<Stream>::arm_timer(std::chrono::milliseconds after) {
  timer_.expires_after(after);
  timer_.async_wait([weak = this->weak_from_this()](const boost::system::error_code& ec) {
    auto self = weak.lock();
    if (ec || !self || self->closed_) return;
    if (self->timer_.expiry() > asio::steady_timer::clock_type::now()) return;  // re-armed
    spdlog::info("{}: closed: {}", self->peer_,
                 self->body_.empty() ? "idle too long" : "a frame took too long to arrive");
    self->shut();
  });
}

template <class Stream>
void Connection<Stream>::read_header() {
  reading_ = true;
  body_.clear();
  arm_timer(context_.config.idle_timeout);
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
        if (length > self->context_.config.max_frame_bytes) {
          self->context_.metrics.bad_frames.fetch_add(1, std::memory_order_relaxed);
          self->fail_and_close(0, Error(ErrorKind::kTooLarge,
                                        "a frame of " + std::to_string(length) +
                                            " bytes is over this server's cap of " +
                                            std::to_string(self->context_.config.max_frame_bytes)));
          return;
        }
        self->read_body(length);
      });
}

template <class Stream>
void Connection<Stream>::read_body(std::uint32_t length) {
  body_.resize(length);
  arm_timer(context_.config.request_timeout);
  asio::async_read(
      stream_, asio::buffer(body_),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t) {
        if (ec) {
          self->shut();
          return;
        }
        self->on_envelope();
      });
}

template <class Stream>
void Connection<Stream>::on_envelope() {
  reading_ = false;
  timer_.cancel();
  proto::Envelope envelope;
  if (body_.empty() || !envelope.ParseFromString(body_)) {
    context_.metrics.bad_frames.fetch_add(1, std::memory_order_relaxed);
    fail_and_close(0, Error(ErrorKind::kProtocol, "a frame that is not a flocke Envelope"));
    return;
  }
  body_.clear();
  if (!envelope.has_request()) {
    fail_and_close(envelope.request_id(),
                   Error(ErrorKind::kProtocol, "a client sends requests, nothing else"));
    return;
  }
  handle_request(envelope.request_id(), std::move(*envelope.mutable_request()));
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
    busy_ = true;
    asio::post(storage_threads_, [self = this->shared_from_this(), id,
                                  hello = std::move(*request.mutable_hello())] {
      std::optional<Caller> caller;
      std::optional<Error> error;
      try {
        caller = self->dispatcher_.authenticate(hello);
      } catch (const Error& e) {
        error = e;
      } catch (const std::exception& e) {
        error = Error(ErrorKind::kIo, e.what());
      }
      asio::post(self->stream_.get_executor(), [self, id, caller, error, client = hello.client()] {
        self->busy_ = false;
        if (error) {
          spdlog::info("{}: refused: {}", self->peer_, error->what());
          self->fail_and_close(id, *error);
          return;
        }
        self->caller_ = caller;
        spdlog::info("{}: {} ({}) connected with {}", self->peer_, caller->name,
                     storage::role_name(caller->role),
                     client.empty() ? "an unnamed client" : client);
        proto::Envelope reply;
        reply.set_request_id(id);
        auto* hello_reply = reply.mutable_response()->mutable_hello();
        hello_reply->set_protocol_version(proto::PROTOCOL_VERSION);
        hello_reply->set_principal(caller->name);
        hello_reply->set_role(std::string(storage::role_name(caller->role)));
        hello_reply->set_server("flocke-server " FLOCKE_VERSION);
        hello_reply->set_max_frame_bytes(self->context_.config.max_frame_bytes);
        hello_reply->set_heartbeat_s(static_cast<std::uint32_t>(
            std::max<std::int64_t>(1, self->context_.config.heartbeat.count() / 1000)));
        self->send(reply);
        self->maybe_continue();
      });
    });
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
    case R::kAppendFrames: append_frames(id, std::move(request)); return;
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
void Connection<Stream>::run_on_storage(std::uint64_t id, proto::Request request) {
  busy_ = true;
  context_.metrics.requests.fetch_add(1, std::memory_order_relaxed);
  const auto kind = request.kind_case();
  // A watch's events wait until its answer is on the wire, so the answer comes first.
  if (kind == proto::Request::kWatchJob || kind == proto::Request::kWatchSession) held_events_[id];
  asio::post(storage_threads_, [self = this->shared_from_this(), id, kind, caller = *caller_,
                                request = std::move(request)] {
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
      spdlog::error("{}: request failed inside the server: {}", self->peer_, e.what());
      error = Error(ErrorKind::kIo, std::string("inside the server: ") + e.what());
    }
    asio::post(self->stream_.get_executor(), [self, id, kind, response = std::move(response),
                                              error = std::move(error)]() mutable {
      self->busy_ = false;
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
        self->send(reply);
      }
      if (const auto held = self->held_events_.find(id); held != self->held_events_.end()) {
        std::vector<proto::Envelope> events = std::move(held->second);
        self->held_events_.erase(held);
        if (!error) {
          for (const auto& e : events) self->send(e);
        }
      }
      self->maybe_continue();
    });
  });
}

template <class Stream>
void Connection<Stream>::append_frames(std::uint64_t id, proto::Request request) {
  auto& r = *request.mutable_append_frames();
  const std::int64_t session = r.session_id();
  if (!sessions_.count(session)) {
    answer_error(id, Error(ErrorKind::kPermissionDenied,
                           "session " + std::to_string(session) +
                               " was not started or resumed on this connection"));
    maybe_continue();
    return;
  }
  ++inflight_batches_;
  const auto received = std::chrono::steady_clock::now();
  auto batch = std::make_shared<proto::FrameBatch>(std::move(*r.mutable_batch()));
  const std::uint64_t first = batch->first_sequence();
  const auto count = static_cast<std::uint32_t>(batch->frames_size());
  context_.ingest.submit(
      session, batch,
      [self = this->shared_from_this(), id, session, first, count, received](
          bool stored, const std::optional<Error>& error) {
        asio::post(self->stream_.get_executor(), [self, id, session, first, count, received, stored,
                                                  error] {
          --self->inflight_batches_;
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
                std::chrono::duration<double>(std::chrono::steady_clock::now() - received).count());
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
      close_after_write_ = true;
      if (!writing_ && writes_.empty()) shut();
    }
    return;
  }
  if (reading_ || busy_ || parked_ || inflight_batches_ >= context_.config.frame_window) return;
  read_header();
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
  write_next();
}

template <class Stream>
void Connection<Stream>::send(const proto::Envelope& envelope, bool droppable) {
  if (closed_) return;
  if (droppable && queued_bytes_ > context_.config.viewer_queue_bytes) {
    const std::uint64_t missed =
        envelope.event().has_frames()
            ? static_cast<std::uint64_t>(envelope.event().frames().frames_size())
            : 0;
    skipped_events_ += missed;
    context_.metrics.events_skipped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  if (droppable && skipped_events_ > 0 && envelope.event().has_frames()) {
    proto::Envelope note;
    note.set_request_id(envelope.request_id());
    note.mutable_event()->set_skipped_frames(skipped_events_);
    skipped_events_ = 0;
    send(note);
  }
  std::string bytes;
  try {
    framing::append_record(envelope, bytes, context_.config.max_frame_bytes);
  } catch (const Error& e) {
    if (envelope.has_error()) return;  // cannot happen: an error is small
    answer_error(envelope.request_id(), e);
    return;
  }
  queued_bytes_ += bytes.size();
  writes_.push_back(std::move(bytes));
  write_next();
}

template <class Stream>
void Connection<Stream>::write_next() {
  if (writing_ || closed_) return;
  if (writes_.empty()) {
    if (close_after_write_) shut();
    return;
  }
  writing_ = true;
  asio::async_write(
      stream_, asio::buffer(writes_.front()),
      [self = this->shared_from_this()](const boost::system::error_code& ec, std::size_t) {
        self->writing_ = false;
        self->queued_bytes_ -= self->writes_.front().size();
        self->writes_.pop_front();
        if (ec) {
          self->shut();
          return;
        }
        self->write_next();
      });
}

template <class Stream>
void Connection<Stream>::deliver(std::uint64_t request_id, const proto::Event& event,
                                 bool droppable) {
  asio::post(stream_.get_executor(), [self = this->shared_from_this(), request_id, event,
                                      droppable] {
    proto::Envelope envelope;
    envelope.set_request_id(request_id);
    *envelope.mutable_event() = event;
    if (const auto held = self->held_events_.find(request_id); held != self->held_events_.end()) {
      held->second.push_back(std::move(envelope));
      return;
    }
    self->send(envelope, droppable);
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
void Connection<Stream>::shut() {
  if (closed_) return;
  closed_ = true;
  reading_ = false;
  timer_.cancel();
  boost::system::error_code ec;
  auto& socket = boost::beast::get_lowest_layer(stream_);
  socket.shutdown(tcp::socket::shutdown_both, ec);
  socket.close(ec);
}

template class Connection<tcp::socket>;
template class Connection<asio::ssl::stream<tcp::socket>>;

}  // namespace flocke::server
