// One client connection: reads length-prefixed Envelopes (cap checked before the body is
// awaited), requires Hello first, runs requests one at a time on the storage threads,
// pipelines frame batches to the ingest thread within a window (a full window stops
// reading: back-pressure through TCP), writes replies and events in order, and closes on
// a bad frame, an idle timeout or a frame that takes too long to arrive. Everything runs
// on the connection's strand; other threads reach it through post().
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "server/event_sink.h"
#include "server/request_dispatcher.h"
#include "server/server_context.h"

namespace flocke::server {

// What the server needs of any connection, whatever its stream.
class ClientConnection : public EventSink {
 public:
  // Stops reading; closes once what is in flight is answered.
  virtual void drain() = 0;
  virtual void close() = 0;
};

template <class Stream>
class Connection : public ClientConnection,
                   public std::enable_shared_from_this<Connection<Stream>> {
 public:
  Connection(ServerContext& context, boost::asio::thread_pool& storage_threads, Stream stream,
             std::string peer);
  ~Connection() override;

  void start();
  void deliver(std::uint64_t request_id, const proto::Event& event, bool droppable) override;
  void drain() override;
  void close() override;

 private:
  void read_header();
  void read_body(std::uint32_t length);
  void on_envelope();
  void handle_request(std::uint64_t id, proto::Request request);
  void run_on_storage(std::uint64_t id, proto::Request request);
  void append_frames(std::uint64_t id, proto::Request request);
  void answer_error(std::uint64_t id, const Error& error);
  void send(const proto::Envelope& envelope, bool droppable = false);
  void write_next();
  void maybe_continue();
  void arm_timer(std::chrono::milliseconds after);
  void fail_and_close(std::uint64_t id, const Error& error);
  void shut();

  ServerContext& context_;
  boost::asio::thread_pool& storage_threads_;
  Stream stream_;
  boost::asio::steady_timer timer_;
  std::string peer_;
  RequestDispatcher dispatcher_;

  std::uint8_t header_[4] = {};
  std::string body_;
  bool reading_ = false;
  bool busy_ = false;  // a request is on the storage threads
  int inflight_batches_ = 0;
  std::optional<std::pair<std::uint64_t, proto::Request>> parked_;  // waits for the batches
  bool draining_ = false;
  bool closed_ = false;
  bool close_after_write_ = false;

  std::optional<Caller> caller_;
  std::set<std::int64_t> sessions_;  // started or resumed here: frames may go to these
  std::map<std::uint64_t, std::vector<proto::Envelope>> held_events_;  // of unanswered watches

  std::deque<std::string> writes_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  std::uint64_t skipped_events_ = 0;
};

using PlainConnection = Connection<boost::asio::ip::tcp::socket>;
using TlsConnection = Connection<boost::asio::ssl::stream<boost::asio::ip::tcp::socket>>;

}  // namespace flocke::server
