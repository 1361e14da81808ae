// The client's socket thread: connect, TLS, framed reads and writes, answers matched to
// requests by id, events to their watches, pings when idle.
#include "client/lib/server_connection.h"

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "proto/framing.h"
#include "proto/wire_error.h"

namespace flocke::client {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {

Error unavailable(const std::string& message) { return Error(ErrorKind::kUnavailable, message); }
Error link_lost(const std::string& message) { return Error(ErrorKind::kLinkLost, message); }

std::pair<std::string, std::string> split_server(const std::string& server) {
  const auto colon = server.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == server.size()) {
    throw Error(ErrorKind::kInvalidArgument,
                "'" + server + "' is not HOST:PORT (such as " + wire::kDefaultServer + ")");
  }
  const std::string port = server.substr(colon + 1);
  // The resolver would take "99999" as a port modulo 65536, and a word as a service name.
  const bool digits = port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  if (!digits || std::stoi(port) < 1 || std::stoi(port) > 65535) {
    throw Error(ErrorKind::kInvalidArgument,
                "'" + server + "': the port must be a number from 1 to 65535");
  }
  return {server.substr(0, colon), port};
}

}  // namespace

struct ServerConnection::Link : std::enable_shared_from_this<Link> {
  struct Waiter {
    std::promise<proto::Response> answer;
    bool answered = false;
    EventHandler on_event;  // set for a watch: kept until the watch ends
  };

  explicit Link(const ConnectOptions& o)
      : options(o), work(asio::make_work_guard(io)), heartbeat(io), connect_timer(io) {}
  virtual ~Link() = default;

  virtual void async_connect(const tcp::resolver::results_type& endpoints,
                             std::function<void(const boost::system::error_code&)> done) = 0;
  virtual void async_read_exact(asio::mutable_buffer buffer,
                                std::function<void(const boost::system::error_code&)> done) = 0;
  virtual void async_write_all(asio::const_buffer buffer,
                               std::function<void(const boost::system::error_code&)> done) = 0;
  virtual tcp::socket& socket() = 0;

  void run() {
    thread = std::thread([self = shared_from_this()] { self->io.run(); });
  }

  // Blocks the caller until connected (and the TLS handshake done) or failed.
  void connect() {
    const auto [host, port] = split_server(options.server);
    std::promise<boost::system::error_code> done;
    auto result = done.get_future();
    asio::post(io, [this, self = shared_from_this(), host = host, port = port, &done] {
      boost::system::error_code ec;
      tcp::resolver resolver(io);
      const auto endpoints = resolver.resolve(host, port, ec);
      if (ec) {
        done.set_value(ec);
        return;
      }
      connect_timer.expires_after(options.connect_timeout);
      connect_timer.async_wait([this, self](const boost::system::error_code& e) {
        if (!e) {
          boost::system::error_code ignored;
          socket().close(ignored);
        }
      });
      async_connect(endpoints, [this, self, &done](const boost::system::error_code& e) {
        connect_timer.cancel();
        done.set_value(e);
      });
    });
    const boost::system::error_code ec = result.get();
    if (ec) {
      throw unavailable(
          "cannot reach flocke-server at " + options.server + ": " +
          (ec == asio::error::operation_aborted ? std::string("timed out") : ec.message()));
    }
    open = true;
    asio::post(io, [self = shared_from_this()] {
      self->read_header();
      self->arm_heartbeat();
    });
  }

  std::future<proto::Response> send(proto::Request request, EventHandler on_event) {
    proto::Envelope envelope;
    const std::uint64_t id = next_id.fetch_add(1);
    envelope.set_request_id(id);
    *envelope.mutable_request() = std::move(request);
    std::string bytes;
    framing::append_record(envelope, bytes, options.max_frame_bytes);  // kTooLarge if over
    std::future<proto::Response> answer;
    {
      std::lock_guard lock(mutex);
      if (!open) {
        std::promise<proto::Response> failed;
        // What the server said of the whole link (a connection cap), if it said anything.
        failed.set_exception(std::make_exception_ptr(
            link_error ? *link_error
                       : link_lost("the link to " + options.server + " is closed" +
                                   (why.empty() ? "" : ": " + why))));
        return failed.get_future();
      }
      Waiter& w = waiters[id];
      w.on_event = std::move(on_event);
      answer = w.answer.get_future();
    }
    asio::post(io, [self = shared_from_this(), bytes = std::move(bytes)]() mutable {
      self->writes.push_back(std::move(bytes));
      self->write_next();
    });
    return answer;
  }

  void write_next() {
    if (writing || writes.empty()) return;
    writing = true;
    last_send = std::chrono::steady_clock::now();
    async_write_all(asio::buffer(writes.front()),
                    [self = shared_from_this()](const boost::system::error_code& ec) {
                      self->writing = false;
                      self->writes.pop_front();
                      if (ec) {
                        self->fail("writing: " + ec.message());
                        return;
                      }
                      self->write_next();
                    });
  }

  void arm_heartbeat() {
    const auto every = std::chrono::seconds(std::max<std::uint32_t>(1, heartbeat_s.load()));
    heartbeat.expires_after(every);
    heartbeat.async_wait([self = shared_from_this(), every](const boost::system::error_code& ec) {
      if (ec || !self->open) return;
      if (std::chrono::steady_clock::now() - self->last_send >= every) {
        proto::Request ping;
        ping.mutable_ping();
        self->send(std::move(ping), {});  // its Pong is simply not awaited
      }
      self->arm_heartbeat();
    });
  }

  void read_header() {
    async_read_exact(asio::buffer(header), [self = shared_from_this()](
                                               const boost::system::error_code& ec) {
      if (ec) {
        self->fail(ec == asio::error::eof ? "the server closed the connection" : ec.message());
        return;
      }
      const std::uint32_t length = framing::decode_header(
          std::span<const std::uint8_t, framing::kHeaderBytes>(self->header));
      if (length > self->options.max_frame_bytes) {
        self->fail("the server sent a frame of " + std::to_string(length) + " bytes, over the cap",
                   ErrorKind::kProtocol);
        return;
      }
      self->body.resize(length);
      self->async_read_exact(asio::buffer(self->body), [self](const boost::system::error_code& e) {
        if (e) {
          self->fail(e.message());
          return;
        }
        self->on_envelope();
        self->read_header();
      });
    });
  }

  void on_envelope() {
    proto::Envelope envelope;
    if (!envelope.ParseFromString(body)) {
      fail("the server sent a frame that is not an Envelope", ErrorKind::kProtocol);
      return;
    }
    const std::uint64_t id = envelope.request_id();
    if (envelope.has_event()) {
      EventHandler handler;
      {
        std::lock_guard lock(mutex);
        if (envelope.event().has_stop() || envelope.event().has_watchers()) {
          handler = robot_handler;
        } else if (const auto it = waiters.find(id); it != waiters.end()) {
          handler = it->second.on_event;
          if (envelope.event().has_watch_ended() && it->second.answered) waiters.erase(it);
        }
      }
      if (handler) handler(envelope.event());
      return;
    }
    std::lock_guard lock(mutex);
    if (id == 0 && envelope.has_error()) {
      // About the whole link (over a connection cap, a frame refused): the close follows,
      // and every open request fails with this, not with a bare "closed".
      link_error = Error(error_kind_of(envelope.error().code()),
                         "flocke-server at " + options.server + ": " + envelope.error().message());
      return;
    }
    const auto it = waiters.find(id);
    if (it == waiters.end()) return;  // a Pong, or an answer nobody waits for
    if (envelope.has_error()) {
      it->second.answer.set_exception(std::make_exception_ptr(
          Error(error_kind_of(envelope.error().code()), envelope.error().message())));
    } else {
      it->second.answer.set_value(envelope.response());
    }
    it->second.answered = true;
    if (!it->second.on_event || envelope.has_error()) waiters.erase(it);
  }

  // The link is gone: every open request fails (kLinkLost, or kProtocol for a peer that
  // does not speak the wire), every watch ends.
  void fail(const std::string& reason, ErrorKind kind = ErrorKind::kLinkLost) {
    std::map<std::uint64_t, Waiter> orphans;
    std::optional<Error> server_said;
    {
      std::lock_guard lock(mutex);
      if (!open && waiters.empty()) return;
      open = false;
      why = link_error ? link_error->what() : reason;
      server_said = link_error;
      orphans.swap(waiters);
    }
    boost::system::error_code ignored;
    socket().close(ignored);
    heartbeat.cancel();
    proto::Event ended;
    ended.mutable_watch_ended()->set_reason("link lost: " + reason);
    for (auto& [id, w] : orphans) {
      if (!w.answered) {
        w.answer.set_exception(std::make_exception_ptr(
            server_said ? *server_said
                        : Error(kind, "lost the link to " + options.server + ": " + reason)));
      }
      if (w.on_event) w.on_event(ended);
    }
  }

  void shutdown() {
    asio::post(io, [self = shared_from_this()] { self->fail("closed by the client"); });
    work.reset();
    if (thread.joinable() && thread.get_id() != std::this_thread::get_id()) thread.join();
  }

  ConnectOptions options;
  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work;
  asio::steady_timer heartbeat;
  asio::steady_timer connect_timer;
  std::thread thread;
  std::mutex mutex;
  std::map<std::uint64_t, Waiter> waiters;
  EventHandler robot_handler;
  std::atomic<bool> open{false};
  std::string why;
  std::optional<Error> link_error;  // what the server said of the whole link (request_id 0)
  std::atomic<std::uint64_t> next_id{1};
  std::deque<std::string> writes;
  bool writing = false;
  std::uint8_t header[framing::kHeaderBytes] = {};
  std::string body;
  std::atomic<std::uint32_t> heartbeat_s{15};  // set from Hello's answer on the caller's thread
  std::chrono::steady_clock::time_point last_send = std::chrono::steady_clock::now();
};

namespace {

using Done = std::function<void(const boost::system::error_code&)>;

// Whole-buffer reads and writes on any Asio stream, plain or TLS.
template <class Stream>
struct StreamLink : ServerConnection::Link {
  template <class... StreamArgs>
  explicit StreamLink(const ConnectOptions& o, StreamArgs&&... args)
      : Link(o), stream(io, std::forward<StreamArgs>(args)...) {}
  void async_read_exact(asio::mutable_buffer buffer, Done done) override {
    asio::async_read(stream, buffer,
                     [done](const boost::system::error_code& ec, std::size_t) { done(ec); });
  }
  void async_write_all(asio::const_buffer buffer, Done done) override {
    asio::async_write(stream, buffer,
                      [done](const boost::system::error_code& ec, std::size_t) { done(ec); });
  }
  Stream stream;
};

struct PlainLink : StreamLink<tcp::socket> {
  explicit PlainLink(const ConnectOptions& o) : StreamLink(o) {}
  void async_connect(const tcp::resolver::results_type& endpoints, Done done) override {
    asio::async_connect(
        stream, endpoints,
        [done](const boost::system::error_code& ec, const tcp::endpoint&) { done(ec); });
  }
  tcp::socket& socket() override { return stream; }
};

// The TLS context must exist before the stream made on it: a base listed first.
struct TlsContext {
  explicit TlsContext(const ConnectOptions& o) : context(asio::ssl::context::tls_client) {
    if (o.tls_verify) {
      context.set_verify_mode(asio::ssl::verify_peer);
      if (o.tls_ca.empty())
        context.set_default_verify_paths();
      else
        context.load_verify_file(o.tls_ca.string());
    } else {
      context.set_verify_mode(asio::ssl::verify_none);
    }
  }
  asio::ssl::context context;
};

struct TlsLink : TlsContext, StreamLink<asio::ssl::stream<tcp::socket>> {
  explicit TlsLink(const ConnectOptions& o) : TlsContext(o), StreamLink(o, context) {}
  void async_connect(const tcp::resolver::results_type& endpoints, Done done) override {
    asio::async_connect(stream.lowest_layer(), endpoints,
                        [this, done](const boost::system::error_code& ec, const tcp::endpoint&) {
                          if (ec) {
                            done(ec);
                            return;
                          }
                          stream.async_handshake(asio::ssl::stream_base::client, done);
                        });
  }
  tcp::socket& socket() override { return stream.next_layer(); }
};

}  // namespace

ServerConnection::ServerConnection(std::shared_ptr<Link> link, proto::HelloReply hello)
    : link_(std::move(link)), hello_(std::move(hello)) {}

ServerConnection::~ServerConnection() { close(); }

std::unique_ptr<ServerConnection> ServerConnection::open(const ConnectOptions& options) {
  split_server(options.server);  // a bad address is no reason to retry
  auto backoff = options.backoff_initial;
  for (int attempt = 1;; ++attempt) {
    std::shared_ptr<Link> link;
    try {
      if (options.tls) {
        link = std::make_shared<TlsLink>(options);
      } else {
        link = std::make_shared<PlainLink>(options);
      }
      link->run();
      link->connect();
      proto::Request hello;
      hello.mutable_hello()->set_protocol_version(proto::PROTOCOL_VERSION);
      hello.mutable_hello()->set_token(options.token);
      hello.mutable_hello()->set_client(options.client_name);
      auto answer = link->send(std::move(hello), {});
      if (answer.wait_for(options.connect_timeout) != std::future_status::ready) {
        throw unavailable("flocke-server at " + options.server + " did not answer Hello within " +
                          std::to_string(options.connect_timeout.count()) + " ms");
      }
      const proto::Response reply = answer.get();  // the server's refusal throws here
      link->heartbeat_s = reply.hello().heartbeat_s();
      // The timer armed at connect ran on the default; the server's interval from now on
      // (re-arming cancels the pending wait), so an idle link is pinged before it times out.
      asio::post(link->io, [link] { link->arm_heartbeat(); });
      return std::unique_ptr<ServerConnection>(new ServerConnection(link, reply.hello()));
    } catch (const Error& e) {
      if (link) link->shutdown();
      const bool retry =
          may_succeed_later(e.kind()) && (options.attempts < 1 || attempt < options.attempts);
      if (!retry) throw;
      std::this_thread::sleep_for(backoff);
      backoff = std::min(options.backoff_max, backoff * 2);
    } catch (const boost::system::system_error& e) {
      if (link) link->shutdown();
      throw Error(ErrorKind::kInvalidArgument, std::string("TLS set-up: ") + e.what());
    }
  }
}

proto::Response ServerConnection::call(const proto::Request& request) {
  auto answer = send(request);
  if (answer.wait_for(link_->options.request_timeout) != std::future_status::ready) {
    throw link_lost("no answer from " + link_->options.server + " within " +
                    std::to_string(link_->options.request_timeout.count() / 1000) + " s");
  }
  return answer.get();
}

std::future<proto::Response> ServerConnection::send(const proto::Request& request) {
  return link_->send(request, {});
}

std::future<proto::Response> ServerConnection::send_watch(const proto::Request& request,
                                                          EventHandler on_event) {
  return link_->send(request, std::move(on_event));
}

void ServerConnection::on_robot_event(EventHandler handler) {
  std::lock_guard lock(link_->mutex);
  link_->robot_handler = std::move(handler);
}

bool ServerConnection::alive() const { return link_->open; }

void ServerConnection::close() {
  if (link_) link_->shutdown();
}

std::string default_server() {
  const char* server = std::getenv("FLOCKE_SERVER");
  return server && *server ? server : wire::kDefaultServer;
}

std::string token_from_file(const std::filesystem::path& path) {
  std::error_code error;
  const auto status = std::filesystem::status(path, error);
  if (error || !std::filesystem::is_regular_file(status)) {
    throw Error(ErrorKind::kInvalidArgument,
                "cannot read the token file " + path.string() + ": " +
                    (error ? error.message() : std::string("not a regular file")));
  }
  using std::filesystem::perms;
  if ((status.permissions() & (perms::group_all | perms::others_all)) != perms::none) {
    throw Error(ErrorKind::kInvalidArgument,
                "the token file " + path.string() +
                    " may be read by others: chmod 600 it (and rotate the token if it leaked)");
  }
  std::ifstream in(path);
  if (!in) {
    throw Error(ErrorKind::kInvalidArgument,
                "cannot read the token file " + path.string() + ": " + std::strerror(errno) +
                    " (is it owned by the user flocke-robot runs as?)");
  }
  std::string token;
  in >> token;
  if (token.empty()) {
    throw Error(ErrorKind::kInvalidArgument, "the token file " + path.string() + " is empty");
  }
  return token;
}

std::string default_token(const std::filesystem::path& data_dir) {
  if (const char* token = std::getenv("FLOCKE_TOKEN"); token && *token) return token;
  std::ifstream in(data_dir / "admin.token");
  std::string token;
  in >> token;
  return token;
}

}  // namespace flocke::client
