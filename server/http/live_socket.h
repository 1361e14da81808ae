// /api/v1/live: a dashboard's WebSocket (Boost.Beast). On open it receives the fleet's
// events and every job's progress; `{"watch_session": "ID"}` adds a live session's
// frames (through the same WatchSession handler and role check as the wire), thinned to
// at most kFramesPerSecond per session. Events reach it as any watcher's do (EventSink):
// past kMaxQueuedBytes unsent, droppable ones are skipped where they are published, so
// a slow browser never slows a robot; it is told how many it missed.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <string>

#include "server/event_sink.h"
#include "server/handlers/access.h"
#include "server/http/closable.h"
#include "server/server_context.h"

namespace flocke::server {

template <class Stream>
class LiveSocket : public EventSink,
                   public Closable,
                   public std::enable_shared_from_this<LiveSocket<Stream>> {
 public:
  static constexpr int kFramesPerSecond = 20;
  static constexpr std::size_t kMaxQueuedBytes = 1u << 20;
  static constexpr std::size_t kMaxMessageBytes = 4096;  // what a browser may send

  LiveSocket(ServerContext& context, boost::asio::thread_pool& storage_threads, Stream stream,
             Caller caller);
  ~LiveSocket() override;
  // Completes the upgrade `request` asked for, then subscribes and reads.
  void start(boost::beast::http::request<boost::beast::http::string_body> request);
  void deliver(std::uint64_t request_id, std::shared_ptr<const SharedEvent> event,
               bool droppable) override;
  void close() override;

 private:
  void read();
  void on_message(const std::string& text);
  void watch(std::int64_t session);
  void send(std::string text, bool droppable);
  void write_next();
  // The JSON a browser gets for `event`, or "" when thinning leaves nothing of it.
  std::string event_json(std::uint64_t request_id, const proto::Event& event);

  ServerContext& context_;
  boost::asio::thread_pool& storage_threads_;
  boost::beast::websocket::stream<Stream> ws_;
  Caller caller_;
  boost::beast::flat_buffer in_;
  std::deque<std::string> out_;
  bool writing_ = false;
  bool closed_ = false;
  std::atomic<std::size_t> queued_bytes_{0};
  std::atomic<std::uint64_t> skipped_{0};
  struct Watched {
    std::chrono::steady_clock::time_point last_sent{};
  };
  std::map<std::int64_t, Watched> sessions_;  // on the socket's executor only
};

}  // namespace flocke::server
