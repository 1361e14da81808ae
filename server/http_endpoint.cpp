// /healthz and /metrics over Beast.
#include "server/http_endpoint.h"

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <memory>

#include "proto/error.h"

namespace flocke::server {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using tcp = asio::ip::tcp;

class HttpExchange : public std::enable_shared_from_this<HttpExchange> {
 public:
  HttpExchange(tcp::socket socket, const HttpEndpoint::Page& metrics,
               const HttpEndpoint::Page& health)
      : stream_(std::move(socket)), metrics_(metrics), health_(health) {}

  void start() {
    stream_.expires_after(std::chrono::seconds(10));
    http::async_read(stream_, buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (!ec) self->respond();
                     });
  }

 private:
  void respond() {
    response_.version(request_.version());
    response_.keep_alive(false);
    response_.set(http::field::server, "flocke-server");
    const std::string target(request_.target());
    if (request_.method() != http::verb::get) {
      response_.result(http::status::method_not_allowed);
      response_.body() = "GET only\n";
    } else if (target == "/healthz") {
      try {
        response_.body() = health_();
        response_.result(http::status::ok);
      } catch (const std::exception& e) {
        response_.result(http::status::service_unavailable);
        response_.body() = std::string("unhealthy: ") + e.what() + "\n";
      }
    } else if (target == "/metrics") {
      response_.result(http::status::ok);
      response_.set(http::field::content_type, "text/plain; version=0.0.4");
      response_.body() = metrics_();
    } else {
      response_.result(http::status::not_found);
      response_.body() = "try /healthz or /metrics\n";
    }
    response_.prepare_payload();
    http::async_write(stream_, response_,
                      [self = shared_from_this()](beast::error_code, std::size_t) {
                        beast::error_code ignored;
                        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                      });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  http::response<http::string_body> response_;
  const HttpEndpoint::Page& metrics_;
  const HttpEndpoint::Page& health_;
};

}  // namespace

HttpEndpoint::HttpEndpoint(asio::io_context& io, const Endpoint& where, Page metrics, Page health)
    : io_(io), acceptor_(io), metrics_(std::move(metrics)), health_(std::move(health)) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(where.host, ec);
  if (ec)
    throw Error(ErrorKind::kInvalidArgument, "--http: '" + where.host + "' is not an IP address");
  const tcp::endpoint endpoint(address, where.port);
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(tcp::acceptor::reuse_address(true));
  acceptor_.bind(endpoint, ec);
  if (ec) {
    throw Error(ErrorKind::kUnavailable,
                "cannot listen for HTTP on " + where.text() + ": " + ec.message() +
                    " (another server running? pick another --http, or --http off)");
  }
  acceptor_.listen();
  port_ = acceptor_.local_endpoint().port();
  accept();
}

void HttpEndpoint::accept() {
  acceptor_.async_accept(
      asio::make_strand(io_), [this](boost::system::error_code ec, tcp::socket socket) {
        if (ec) return;  // closed
        std::make_shared<HttpExchange>(std::move(socket), metrics_, health_)->start();
        accept();
      });
}

void HttpEndpoint::close() {
  boost::system::error_code ec;
  acceptor_.close(ec);
}

}  // namespace flocke::server
