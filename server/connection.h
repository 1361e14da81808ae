// One client connection: reads length-prefixed Envelopes, requires Hello first, runs
// requests one at a time on the storage threads, pipelines frame batches to the ingest
// thread within a window, writes replies and events in order, and closes on a bad frame,
// an idle timeout or a frame that takes too long to arrive. Everything runs on the
// connection's strand; other threads reach it through post().
//
// What a hostile client can hold of it is bounded: before Hello only a frame of
// max_hello_frame_bytes is read (a larger header is refused unread) and the Hello must
// arrive within hello_timeout; after it, a large frame is read in pieces as it arrives; a
// Hello from an address that sent wrong tokens waits its turn (LoginThrottle); requests
// are not read while more than reply_queue_bytes of replies are queued (back-pressure
// through TCP, as for frame batches), nor started while the address's replies are over
// reply_queue_bytes_per_address (they wait to be woken); a connection that takes nothing
// of what waits for write_stall_timeout is closed, and one closing gets 10 s at most;
// droppable events are skipped past viewer_queue_bytes (or the address's
// viewer_queue_bytes_per_address) before anything is queued, and an event sent to many
// watchers is serialised once.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "server/connection_limits.h"
#include "server/event_sink.h"
#include "server/request_dispatcher.h"
#include "server/server_context.h"
#include "server/write_queue.h"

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
  // `place` is the one the acceptor took for it in context.connection_limits, which the
  // destructor gives back (nullptr for a connection refused over a cap). `address` is the
  // peer's IP, `peer` how the log names it.
  Connection(ServerContext& context, boost::asio::thread_pool& storage_threads, Stream stream,
             std::shared_ptr<ConnectionLimits::Address> place, std::string address,
             std::string peer);
  ~Connection() override;

  void start();
  // Instead of start(), for a connection over a cap: the reason as an UNAVAILABLE
  // ErrorReply, then the close.
  void start_refused(const std::string& why);
  void deliver(std::uint64_t request_id, std::shared_ptr<const SharedEvent> event,
               bool droppable) override;
  void drain() override;
  void close() override;

 private:
  using Clock = std::chrono::steady_clock;
  struct HeldEvent {
    std::shared_ptr<const SharedEvent> event;
    bool droppable = false;
  };

  void read_header();
  void read_body(std::uint32_t length);
  void read_body_piece();
  void on_envelope();
  void handle_request(std::uint64_t id, proto::Request request);
  void check_hello(std::uint64_t id, proto::Hello hello);
  void on_hello_checked(std::uint64_t id, std::optional<Caller> caller,
                        std::optional<Error> error, const std::string& client);
  void run_on_storage(std::uint64_t id, proto::Request request);
  void wait_for_address(std::uint64_t id, proto::Request request);
  void resume_waiting();
  std::int64_t reply_budget() const;
  bool behind() const;  // droppable events are skipped
  void account_replies();
  void append_frames(std::uint64_t id, proto::Request request, std::size_t frame_bytes);
  void answer_error(std::uint64_t id, const Error& error);
  // Queues the envelope; returns its framed size (0 if it was not queued).
  std::size_t send(const proto::Envelope& envelope);
  void send_event(std::uint64_t request_id, const std::shared_ptr<const SharedEvent>& event,
                  bool droppable);
  void count_skipped(const SharedEvent& event);
  void write_next();
  void maybe_continue();
  void watch_for_stall();
  void arm_close_deadline();
  void shut_after(Clock::duration delay);
  void arm_read_timer(Clock::time_point deadline);
  void fail_and_close(std::uint64_t id, const Error& error);
  void finish_close();
  void discard_input();
  void shut();

  ServerContext& context_;
  boost::asio::thread_pool& storage_threads_;
  Stream stream_;
  boost::asio::steady_timer read_timer_;   // Hello, idle, frame and closing deadlines
  boost::asio::steady_timer stall_timer_;  // replies unread
  boost::asio::steady_timer login_timer_;  // a Hello waiting its address's turn
  std::shared_ptr<ConnectionLimits::Address> place_;
  std::string address_;
  std::string peer_;
  RequestDispatcher dispatcher_;
  Clock::time_point hello_deadline_;

  std::uint8_t header_[4] = {};
  std::string body_;
  std::uint32_t body_length_ = 0;
  bool reading_ = false;
  bool reading_body_ = false;
  bool busy_ = false;  // a request (or a Hello) is being answered
  bool request_waited_ = false;  // ... and it waited for its address's replies
  std::optional<std::pair<std::uint64_t, proto::Request>> waiting_request_;  // ... waits now
  int inflight_batches_ = 0;
  std::size_t inflight_batch_bytes_ = 0;
  std::optional<std::pair<std::uint64_t, proto::Request>> parked_;  // waits for the batches
  bool draining_ = false;
  bool closed_ = false;
  bool close_after_write_ = false;
  bool lingering_ = false;

  std::optional<Caller> caller_;
  std::set<std::int64_t> sessions_;  // started or resumed here: frames may go to these
  std::map<std::uint64_t, std::vector<HeldEvent>> held_events_;  // of unanswered watches

  WriteQueue writes_;
  bool writing_ = false;
  std::int64_t accounted_reply_bytes_ = 0;  // writes_.held_owned_bytes() as place_ has it
  std::int64_t accounted_event_bytes_ = 0;  // and the rest of writes_.held_bytes()
  bool heavy_ = false;  // large frames or replies since the last memory trim
  bool stall_watched_ = false;
  Clock::time_point last_write_progress_;
  // Read by deliver() on other threads, so a viewer that is behind is skipped there.
  std::atomic<std::size_t> queued_bytes_{0};  // writes_.held_bytes()
  std::atomic<std::uint64_t> skipped_frames_{0};
};

using PlainConnection = Connection<boost::asio::ip::tcp::socket>;
using TlsConnection = Connection<boost::asio::ssl::stream<boost::asio::ip::tcp::socket>>;

}  // namespace flocke::server
