// The HTTP port: accept, then per connection read a request, answer it, and read the next.
#include "server/http/http_server.h"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>

#include <mutex>
#include <vector>

#include "proto/error.h"
#include "server/connection_limits.h"
#include "server/http/api_routes.h"
#include "server/http/closable.h"
#include "server/http/json_wire.h"
#include "server/http/live_socket.h"
#include "server/http/web_assets.h"

namespace flocke::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

struct HttpServer::Shared {
  Shared(asio::io_context& io, asio::thread_pool& storage, ServerContext& context,
         asio::ssl::context* tls, Page metrics, Page health)
      : io(io),
        storage(storage),
        context(context),
        tls(tls),
        acceptor(io),
        retry(io),
        api(context),
        metrics(std::move(metrics)),
        health(std::move(health)) {}

  asio::io_context& io;
  asio::thread_pool& storage;
  ServerContext& context;
  asio::ssl::context* tls;
  tcp::acceptor acceptor;
  asio::steady_timer retry;  // after an accept error (out of file descriptors)
  ApiRoutes api;
  Page metrics;
  Page health;
  std::uint16_t port = 0;

  std::mutex open_mutex;
  std::vector<std::weak_ptr<Closable>> open;  // every session and socket, for close()
  void track(std::weak_ptr<Closable> c) {
    std::lock_guard lock(open_mutex);
    std::erase_if(open, [](const auto& w) { return w.expired(); });
    open.push_back(std::move(c));
  }
};

namespace {

// What every page and answer carries; pages also the Content-Security-Policy that
// keeps anything but our own scripts and styles from running in them.
void set_common_headers(http::response<http::string_body>& r, bool page) {
  r.set(http::field::server, "flocke-server");
  r.set("X-Content-Type-Options", "nosniff");
  r.set(http::field::cache_control, "no-store");
  if (page) {
    r.set("Content-Security-Policy",
          "default-src 'self'; connect-src 'self'; img-src 'self' data:; style-src 'self'; "
          "script-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'self'");
    r.set("X-Frame-Options", "DENY");
    r.set("Referrer-Policy", "no-referrer");
  }
}

// A page path the dashboard routes itself: the one index.html.
bool is_dashboard_path(const std::string& path) {
  return path == "/" || path == "/index.html" || path.rfind("/app/", 0) == 0;
}

template <class Stream>
class HttpSession : public Closable, public std::enable_shared_from_this<HttpSession<Stream>> {
 public:
  HttpSession(std::shared_ptr<HttpServer::Shared> shared, Stream stream, std::string address)
      : shared_(std::move(shared)),
        stream_(std::move(stream)),
        address_(std::move(address)),
        throttle_timer_(stream_.get_executor()) {
    shared_->context.metrics.http_connections.fetch_add(1, std::memory_order_relaxed);
  }
  ~HttpSession() override {
    shared_->context.metrics.http_connections.fetch_sub(1, std::memory_order_relaxed);
  }

  void start() {
    if constexpr (std::is_same_v<Stream, beast::tcp_stream>) {
      read();
    } else {
      beast::get_lowest_layer(stream_).expires_after(shared_->context.config.http_request_timeout);
      stream_.async_handshake(asio::ssl::stream_base::server,
                              [self = this->shared_from_this()](beast::error_code ec) {
                                if (!ec) self->read();
                              });
    }
  }

  void close() override {
    asio::post(stream_.get_executor(), [self = this->shared_from_this()] {
      beast::error_code ec;
      beast::get_lowest_layer(self->stream_).socket().close(ec);
    });
  }

 private:
  using Response = http::response<http::string_body>;

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(shared_->context.config.http_max_body_bytes);
    // The whole request within the timeout: a slow or idle client is closed.
    beast::get_lowest_layer(stream_).expires_after(shared_->context.config.http_request_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                       self->on_read(ec);
                     });
  }

  void on_read(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == asio::error::operation_aborted || ec == asio::error::connection_reset ||
        ec == asio::error::eof)
      return shut();
    if (ec == http::error::body_limit) {
      return answer_and_close(
          413,
          error_json(ErrorKind::kTooLarge,
                     "the body is over http_max_body_bytes (" +
                         std::to_string(shared_->context.config.http_max_body_bytes) + " bytes)"));
    }
    if (ec == http::error::header_limit) {
      return answer_and_close(431, error_json(ErrorKind::kTooLarge, "the headers are over 16 KiB"));
    }
    if (ec)
      return answer_and_close(
          400, error_json(ErrorKind::kInvalidArgument, "not an HTTP request: " + ec.message()));
    request_ = parser_->release();
    shared_->context.metrics.http_requests.fetch_add(1, std::memory_order_relaxed);
    route();
  }

  void route() {
    const std::string target(request_.target());
    const std::string path = target.substr(0, target.find('?'));
    if (beast::websocket::is_upgrade(request_)) return upgrade(path);
    if (path.rfind("/api/", 0) == 0) return api(target);
    if (request_.method() != http::verb::get && request_.method() != http::verb::head)
      return answer(405, "text/plain", "GET only\n", false);
    if (path == "/healthz") {
      // Asks the store: on a storage thread.
      return on_storage(
          [health = shared_->health]() -> std::pair<int, std::string> {
            try {
              return {200, health()};
            } catch (const std::exception& e) {
              return {503, std::string("unhealthy: ") + e.what() + "\n"};
            }
          },
          "text/plain");
    }
    if (path == "/metrics")
      return on_storage(
          [metrics = shared_->metrics]() -> std::pair<int, std::string> {
            return {200, metrics()};
          },
          "text/plain; version=0.0.4");
    const WebAsset* asset = find_web_asset(is_dashboard_path(path) ? "/" : path);
    if (asset != nullptr)
      return answer(200, std::string(asset->content_type), std::string(asset->bytes), true);
    answer(404, "text/plain", "no page " + path.substr(0, 200) + " (the dashboard is at /)\n",
           false);
  }

  template <class Work>
  void on_storage(Work work, std::string content_type) {
    asio::post(shared_->storage, [self = this->shared_from_this(), work = std::move(work),
                                  content_type = std::move(content_type)] {
      auto [status, body] = work();
      asio::post(self->stream_.get_executor(),
                 [self, status = status, body = std::move(body), content_type]() mutable {
                   self->answer(status, content_type, std::move(body), false);
                 });
    });
  }

  void api(const std::string& target) {
    HttpCall call;
    call.method = std::string(request_.method_string());
    call.target = target;
    call.body = std::move(request_.body());
    call.cookie = std::string(request_[http::field::cookie]);
    call.authorization = std::string(request_[http::field::authorization]);
    call.csrf = std::string(request_["X-CSRF-Token"]);
    call.address = address_;
    if (!ApiRoutes::presents_token(call)) return run_api(std::move(call));
    // A token: after wrong ones from this address, it waits its turn first (as Hellos do).
    const auto wait = shared_->context.logins.admit(address_, std::chrono::steady_clock::now());
    if (!wait) {
      return answer(
          503, "application/json",
          error_json(ErrorKind::kUnavailable,
                     "too many wrong tokens from this address: try again in a few seconds"),
          false);
    }
    if (*wait <= std::chrono::steady_clock::duration::zero()) return run_api(std::move(call));
    shared_->context.metrics.logins_delayed.fetch_add(1, std::memory_order_relaxed);
    throttle_timer_.expires_after(*wait);
    throttle_timer_.async_wait(
        [self = this->shared_from_this(), call = std::move(call)](beast::error_code ec) mutable {
          if (!ec) self->run_api(std::move(call));
        });
  }

  void run_api(HttpCall call) {
    asio::post(shared_->storage, [self = this->shared_from_this(), call = std::move(call)] {
      HttpAnswer result = self->shared_->api.answer(call);
      asio::post(self->stream_.get_executor(), [self, result = std::move(result)]() mutable {
        Response r =
            self->response(result.status, "application/json", std::move(result.body), false);
        for (auto& [name, value] : result.headers) r.insert(name, value);
        self->write(std::move(r));
      });
    });
  }

  void upgrade(const std::string& path) {
    if (path != "/api/v1/live")
      return answer(404, "text/plain", "the WebSocket is /api/v1/live\n", false);
    // A page of another site may open a WebSocket with our cookie: only our own origin.
    const std::string origin(request_[http::field::origin]);
    const std::string host(request_[http::field::host]);
    const std::string scheme = std::is_same_v<Stream, beast::tcp_stream> ? "http://" : "https://";
    if (!origin.empty() && origin != scheme + host)
      return answer(403, "application/json",
                    error_json(ErrorKind::kPermissionDenied, "a WebSocket from another origin"),
                    false);
    const auto session = shared_->api.session_of_cookie(std::string(request_[http::field::cookie]));
    if (!session)
      return answer(401, "application/json",
                    error_json(ErrorKind::kUnauthenticated, "not logged in"), false);
    if (session->caller.role == storage::Role::kRobot)
      return answer(403, "application/json",
                    error_json(ErrorKind::kPermissionDenied, "robots have no dashboard"), false);
    auto socket = std::make_shared<LiveSocket<Stream>>(shared_->context, shared_->storage,
                                                       std::move(stream_), session->caller);
    shared_->track(socket);
    socket->start(std::move(request_));
  }

  Response response(int status, const std::string& content_type, std::string body, bool page) {
    Response r;
    r.version(request_.version());
    r.result(static_cast<http::status>(status));
    r.keep_alive(request_.keep_alive() && status < 400);
    set_common_headers(r, page);
    r.set(http::field::content_type, content_type);
    r.body() = std::move(body);
    r.prepare_payload();
    if (request_.method() == http::verb::head) r.body().clear();
    return r;
  }

  void answer(int status, const std::string& content_type, std::string body, bool page) {
    write(response(status, content_type, std::move(body), page));
  }

  // For requests that could not be read: say why, then close.
  void answer_and_close(int status, std::string json) {
    Response r;
    r.version(11);
    r.result(static_cast<http::status>(status));
    r.keep_alive(false);
    set_common_headers(r, false);
    r.set(http::field::content_type, "application/json");
    r.body() = std::move(json);
    r.prepare_payload();
    write(std::move(r));
  }

  void write(Response r) {
    response_ = std::make_unique<Response>(std::move(r));
    beast::get_lowest_layer(stream_).expires_after(shared_->context.config.http_request_timeout);
    http::async_write(stream_, *response_,
                      [self = this->shared_from_this()](beast::error_code ec, std::size_t) {
                        if (ec) return self->shut();
                        if (!self->response_->keep_alive()) return self->shut();
                        self->response_.reset();
                        self->read();
                      });
  }

  void shut() {
    beast::error_code ec;
    beast::get_lowest_layer(stream_).socket().shutdown(tcp::socket::shutdown_send, ec);
    beast::get_lowest_layer(stream_).close();
  }

  std::shared_ptr<HttpServer::Shared> shared_;
  Stream stream_;
  std::string address_;
  asio::steady_timer throttle_timer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  http::request<http::string_body> request_;
  std::unique_ptr<Response> response_;
};

}  // namespace

HttpServer::HttpServer(asio::io_context& io, asio::thread_pool& storage_threads,
                       ServerContext& context, const Endpoint& where, asio::ssl::context* tls,
                       Page metrics, Page health)
    : shared_(std::make_shared<Shared>(io, storage_threads, context, tls, std::move(metrics),
                                       std::move(health))) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(where.host, ec);
  if (ec)
    throw Error(ErrorKind::kInvalidArgument, "--http: '" + where.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, where.port);
  auto& acceptor = shared_->acceptor;
  acceptor.open(endpoint.protocol());
  acceptor.set_option(tcp::acceptor::reuse_address(true));
  acceptor.bind(endpoint, ec);
  if (ec) {
    throw Error(ErrorKind::kUnavailable,
                "cannot listen for HTTP on " + where.text() + ": " + ec.message() +
                    " (another server running? pick another --http, or --http off)");
  }
  acceptor.listen();
  shared_->port = acceptor.local_endpoint().port();
  accept();
}

HttpServer::~HttpServer() = default;

std::uint16_t HttpServer::port() const { return shared_->port; }

void HttpServer::accept() {
  shared_->acceptor.async_accept(
      asio::make_strand(shared_->io),
      [shared = shared_, this](boost::system::error_code ec, tcp::socket socket) {
        if (ec == asio::error::operation_aborted || !shared->acceptor.is_open()) return;
        if (!ec) {
          const auto open = shared->context.metrics.http_connections.load() +
                            shared->context.metrics.live_sockets.load();
          boost::system::error_code peer_ec;
          const auto peer = socket.remote_endpoint(peer_ec);
          if (open >= static_cast<std::int64_t>(shared->context.config.http_max_connections) ||
              peer_ec) {
            socket.close(peer_ec);  // over the cap: closed at once, nothing read
          } else if (shared->tls) {
            auto s = std::make_shared<HttpSession<beast::ssl_stream<beast::tcp_stream>>>(
                shared, beast::ssl_stream<beast::tcp_stream>(std::move(socket), *shared->tls),
                address_key(peer.address()));
            shared->track(s);
            s->start();
          } else {
            auto s = std::make_shared<HttpSession<beast::tcp_stream>>(
                shared, beast::tcp_stream(std::move(socket)), address_key(peer.address()));
            shared->track(s);
            s->start();
          }
        }
        if (!ec) return accept();
        // An error (out of file descriptors) must not stop the port, nor spin: retry soon.
        shared->retry.expires_after(std::chrono::milliseconds(100));
        shared->retry.async_wait([shared, this](boost::system::error_code wait_ec) {
          if (!wait_ec && shared->acceptor.is_open()) accept();
        });
      });
}

void HttpServer::close() {
  boost::system::error_code ec;
  shared_->acceptor.close(ec);
  shared_->retry.cancel();
  std::vector<std::weak_ptr<Closable>> open;
  {
    std::lock_guard lock(shared_->open_mutex);
    open.swap(shared_->open);
  }
  for (auto& w : open)
    if (auto c = w.lock()) c->close();
}

}  // namespace flocke::server
