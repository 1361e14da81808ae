// A small HTTP/1.1 and WebSocket client for tests of the HTTP port (Boost.Beast, blocking):
// one request per call, its status, headers and body.
#pragma once

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <map>
#include <string>

namespace flocke::testing {

struct HttpReply {
  int status = 0;
  std::multimap<std::string, std::string> headers;
  std::string body;
  std::string header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

inline HttpReply http_request(unsigned port, const std::string& method, const std::string& target,
                              const std::string& body = "",
                              const std::map<std::string, std::string>& headers = {}) {
  namespace beast = boost::beast;
  namespace http = beast::http;
  boost::asio::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::seconds(20));
  stream.connect(boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                                                static_cast<unsigned short>(port)));
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [name, value] : headers) request.set(name, value);
  request.body() = body;
  request.prepare_payload();
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64u << 20);
  http::read(stream, buffer, parser);
  HttpReply reply;
  reply.status = static_cast<int>(parser.get().result_int());
  for (const auto& field : parser.get())
    reply.headers.emplace(std::string(field.name_string()), std::string(field.value()));
  reply.body = parser.get().body();
  beast::error_code ec;
  stream.socket().shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  return reply;
}

// A WebSocket to the server's /api/v1/live, with a cookie.
class LiveClient {
 public:
  LiveClient(unsigned port, const std::string& cookie, const std::string& origin = "") : ws_(io_) {
    namespace beast = boost::beast;
    const std::string host = "127.0.0.1:" + std::to_string(port);
    beast::get_lowest_layer(ws_).connect(boost::asio::ip::tcp::endpoint(
        boost::asio::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port)));
    ws_.set_option(beast::websocket::stream_base::decorator(
        [cookie, origin, host](beast::websocket::request_type& r) {
          r.set(beast::http::field::cookie, cookie);
          r.set(beast::http::field::origin, origin.empty() ? "http://" + host : origin);
        }));
    ws_.handshake(host, "/api/v1/live");
  }
  void send(const std::string& text) { ws_.write(boost::asio::buffer(text)); }
  int native_handle() { return boost::beast::get_lowest_layer(ws_).socket().native_handle(); }
  // The next message, or "" after `timeout`.
  std::string next(std::chrono::milliseconds timeout) {
    boost::beast::get_lowest_layer(ws_).expires_after(timeout);
    boost::beast::flat_buffer buffer;
    boost::beast::error_code ec;
    ws_.read(buffer, ec);
    if (ec) return "";
    return boost::beast::buffers_to_string(buffer.data());
  }

 private:
  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
};

}  // namespace flocke::testing
