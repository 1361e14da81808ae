// The HTTP port (Boost.Beast): the dashboard (server/web, compiled in), the JSON API under
// /api/v1/ (api_routes.h), its WebSocket /api/v1/live (live_socket.h), /healthz and
// /metrics. TLS when the wire is TLS. Kept-alive connections; a request must arrive whole
// within http_request_timeout and a body over http_max_body_bytes is refused before it is
// read; at most http_max_connections open.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/ssl.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "server/server_config.h"
#include "server/server_context.h"

namespace flocke::server {

class HttpServer {
 public:
  using Page = std::function<std::string()>;
  // Binds now (Error(kUnavailable) naming the address if it is taken). `tls`: null for
  // plain HTTP.
  HttpServer(boost::asio::io_context& io, boost::asio::thread_pool& storage_threads,
             ServerContext& context, const Endpoint& where, boost::asio::ssl::context* tls,
             Page metrics, Page health);
  ~HttpServer();
  std::uint16_t port() const;
  void close();

  struct Shared;

 private:
  void accept();
  std::shared_ptr<Shared> shared_;
};

}  // namespace flocke::server
