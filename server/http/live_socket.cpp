// The dashboard's live feed.
#include "server/http/live_socket.h"

#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket/ssl.hpp>
#include <nlohmann/json.hpp>

#include "server/http/json_wire.h"
#include "server/request_dispatcher.h"

namespace flocke::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using Clock = std::chrono::steady_clock;

template <class Stream>
LiveSocket<Stream>::LiveSocket(ServerContext& context, asio::thread_pool& storage_threads,
                               Stream stream, Caller caller)
    : context_(context),
      storage_threads_(storage_threads),
      ws_(std::move(stream)),
      caller_(std::move(caller)) {
  context_.metrics.live_sockets.fetch_add(1, std::memory_order_relaxed);
}

template <class Stream>
LiveSocket<Stream>::~LiveSocket() {
  context_.metrics.live_sockets.fetch_sub(1, std::memory_order_relaxed);
}

template <class Stream>
void LiveSocket<Stream>::start(beast::http::request<beast::http::string_body> request) {
  beast::get_lowest_layer(ws_).expires_never();
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(kMaxMessageBytes);
  ws_.async_accept(request, [self = this->shared_from_this()](beast::error_code ec) {
    if (ec) return;
    const std::weak_ptr<EventSink> sink = self;
    self->context_.hub.watch_fleet(WatchHub::Watcher{sink, 0});
    self->context_.hub.watch_all_jobs(WatchHub::Watcher{sink, 0});
    self->read();
  });
}

template <class Stream>
void LiveSocket<Stream>::read() {
  ws_.async_read(in_, [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) {
      self->closed_ = true;  // closed by the browser, a timeout, or an oversized message
      return;
    }
    const std::string text = beast::buffers_to_string(self->in_.data());
    self->in_.consume(self->in_.size());
    self->on_message(text);
    self->read();
  });
}

template <class Stream>
void LiveSocket<Stream>::on_message(const std::string& text) {
  const auto error = [this](const std::string& message) {
    send(error_json(ErrorKind::kInvalidArgument, message), false);
  };
  nlohmann::json message = nlohmann::json::parse(text, nullptr, false);
  const auto session_id = [&](const char* key) -> std::int64_t {
    const auto& v = message[key];
    if (v.is_number_integer()) return v.get<std::int64_t>();
    if (v.is_string()) {
      try {
        return std::stoll(v.get<std::string>());
      } catch (const std::exception&) {
      }
    }
    return 0;
  };
  if (!message.is_object())
    return error("send {\"watch_session\": \"ID\"} or {\"unwatch_session\": \"ID\"}");
  if (message.contains("watch_session")) {
    const std::int64_t id = session_id("watch_session");
    if (id <= 0) return error("watch_session takes a session id");
    watch(id);
  } else if (message.contains("unwatch_session")) {
    const std::int64_t id = session_id("unwatch_session");
    sessions_.erase(id);
    context_.hub.unwatch_session(id, this);
  } else {
    error("send {\"watch_session\": \"ID\"} or {\"unwatch_session\": \"ID\"}");
  }
}

template <class Stream>
void LiveSocket<Stream>::watch(std::int64_t session) {
  // WatchSession through the dispatcher: the wire's role check, and the hub's subscription.
  asio::post(storage_threads_, [self = this->shared_from_this(), session] {
    proto::Request request;
    request.mutable_watch_session()->set_session_id(session);
    std::string answer;
    bool ok = false;
    try {
      RequestDispatcher dispatcher(self->context_);
      const auto response = dispatcher.handle(
          self->caller_, request,
          RequestOrigin{static_cast<std::uint64_t>(session), std::weak_ptr<EventSink>(self)});
      answer = "{\"watching\":" + response_json(response) + "}";
      ok = true;
    } catch (const Error& e) {
      answer = error_json(e.kind(), e.what());
    } catch (const std::exception& e) {
      answer = error_json(ErrorKind::kIo, e.what());
    }
    asio::post(self->ws_.get_executor(), [self, session, ok, answer = std::move(answer)]() mutable {
      if (ok) self->sessions_.try_emplace(session);
      self->send(std::move(answer), false);
    });
  });
}

template <class Stream>
std::string LiveSocket<Stream>::event_json(std::uint64_t request_id, const proto::Event& event) {
  switch (event.kind_case()) {
    case proto::Event::kFrames: {
      const auto session = static_cast<std::int64_t>(request_id);
      const auto it = sessions_.find(session);
      if (it == sessions_.end() || event.frames().frames_size() == 0) return {};
      // At most kFramesPerSecond: as many as the time since the last message allows,
      // spread over the batch and ending with its newest frame.
      const auto now = Clock::now();
      const auto since = now - it->second.last_sent;
      const long budget = std::min<long>(
          {kFramesPerSecond,
           static_cast<long>(since / std::chrono::milliseconds(1000 / kFramesPerSecond)),
           static_cast<long>(event.frames().frames_size())});
      if (budget <= 0) return {};
      it->second.last_sent = now;
      proto::FrameBatch thinned;
      const int n = event.frames().frames_size();
      for (long k = budget; k >= 1; --k) {
        const int index = n - 1 - static_cast<int>((k - 1) * n / budget);
        *thinned.add_frames() = event.frames().frames(index);
      }
      thinned.set_first_sequence(thinned.frames(0).sequence());
      // {"frames": {"session_id": "ID", "first_sequence": ..., "frames": [...]}}
      return "{\"frames\":{\"session_id\":\"" + std::to_string(session) + "\"," +
             to_json(thinned).substr(1) + "}";
    }
    case proto::Event::kJobProgress: return "{\"job\":" + to_json(event.job_progress()) + "}";
    case proto::Event::kFleet: return "{\"fleet\":" + to_json(event.fleet()) + "}";
    case proto::Event::kWatchEnded:
      sessions_.erase(static_cast<std::int64_t>(request_id));
      if (request_id == 0) return {};
      return "{\"watch_ended\":{\"session_id\":\"" + std::to_string(request_id) +
             "\",\"reason\":" + nlohmann::json(event.watch_ended().reason()).dump() + "}}";
    default: return {};
  }
}

template <class Stream>
void LiveSocket<Stream>::deliver(std::uint64_t request_id, std::shared_ptr<const SharedEvent> event,
                                 bool droppable) {
  if (droppable && queued_bytes_.load(std::memory_order_relaxed) > kMaxQueuedBytes) {
    skipped_.fetch_add(1, std::memory_order_relaxed);  // behind: skipped where published
    return;
  }
  asio::post(ws_.get_executor(), [self = this->shared_from_this(), request_id, event, droppable] {
    if (self->closed_) return;
    proto::Envelope envelope;
    if (!envelope.ParseFromString(event->envelope_bytes) || !envelope.has_event()) return;
    std::string text = self->event_json(request_id, envelope.event());
    if (!text.empty()) self->send(std::move(text), droppable);
  });
}

template <class Stream>
void LiveSocket<Stream>::send(std::string text, bool droppable) {
  if (closed_) return;
  if (droppable && queued_bytes_.load() > kMaxQueuedBytes) {
    skipped_.fetch_add(1);
    return;
  }
  if (const std::uint64_t skipped = skipped_.exchange(0); skipped > 0) {
    std::string note = "{\"skipped\":" + std::to_string(skipped) + "}";
    queued_bytes_.fetch_add(note.size());
    out_.push_back(std::move(note));
  }
  queued_bytes_.fetch_add(text.size());
  out_.push_back(std::move(text));
  write_next();
}

template <class Stream>
void LiveSocket<Stream>::write_next() {
  if (writing_ || out_.empty() || closed_) return;
  writing_ = true;
  ws_.text(true);
  ws_.async_write(asio::buffer(out_.front()),
                  [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                    self->writing_ = false;
                    self->queued_bytes_.fetch_sub(self->out_.front().size());
                    self->out_.pop_front();
                    if (ec) {
                      self->closed_ = true;
                      return;
                    }
                    self->write_next();
                  });
}

template <class Stream>
void LiveSocket<Stream>::close() {
  asio::post(ws_.get_executor(), [self = this->shared_from_this()] {
    self->closed_ = true;
    beast::error_code ec;
    beast::get_lowest_layer(self->ws_).socket().close(ec);
  });
}

template class LiveSocket<beast::tcp_stream>;
template class LiveSocket<beast::ssl_stream<beast::tcp_stream>>;

}  // namespace flocke::server
