// The HTTP port (Boost.Beast): GET /healthz ("ok" while the store answers) and GET
// /metrics (Prometheus text). One request per connection, small and read-only.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>

#include <cstdint>
#include <functional>
#include <string>

#include "server/server_config.h"

namespace flocke::server {

class HttpEndpoint {
 public:
  using Page = std::function<std::string()>;
  // Binds now (Error(kUnavailable) naming the address if it is taken).
  HttpEndpoint(boost::asio::io_context& io, const Endpoint& where, Page metrics, Page health);
  std::uint16_t port() const { return port_; }
  void close();

 private:
  void accept();
  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  Page metrics_;
  Page health_;
  std::uint16_t port_ = 0;
};

}  // namespace flocke::server
