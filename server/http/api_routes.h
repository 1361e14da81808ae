// /api/v1/: the JSON API. Each route turns an HTTP request into the wire's Request and
// hands it to RequestDispatcher, so the dashboard and curl meet the same handlers and
// the same role checks as robots and the CLI. Who calls is a dashboard session's cookie
// (changes need its CSRF token too) or an `Authorization: Bearer TOKEN` header.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "server/http/web_sessions.h"
#include "server/request_dispatcher.h"
#include "server/server_context.h"

namespace flocke::server {

struct HttpCall {
  std::string method;  // "GET", "POST", "DELETE"
  std::string target;  // path and query, as sent
  std::string body;
  std::string cookie;         // the Cookie header
  std::string authorization;  // the Authorization header
  std::string csrf;           // the X-CSRF-Token header
  std::string address;        // the peer's address_key, for the wrong-token throttle
};

struct HttpAnswer {
  int status = 200;
  std::string body;  // JSON
  std::vector<std::pair<std::string, std::string>> headers;
};

class ApiRoutes {
 public:
  explicit ApiRoutes(ServerContext& context);

  // Runs on a storage thread: it may wait on the store.
  HttpAnswer answer(const HttpCall& call);
  // Whether the call presents a token (login, Bearer): the server makes it wait its
  // address's turn after wrong tokens first.
  static bool presents_token(const HttpCall& call);
  // The dashboard session a Cookie header names, if it is open.
  std::optional<WebSession> session_of_cookie(const std::string& cookie);
  // The caller of a call (cookie or Bearer); Error(kUnauthenticated) without one,
  // Error(kPermissionDenied) for a change made with a cookie but without its CSRF token.
  Caller caller_of(const HttpCall& call);

  static constexpr const char* kCookieName = "flocke_session";

 private:
  HttpAnswer login(const HttpCall& call);
  HttpAnswer logout(const HttpCall& call);
  HttpAnswer me(const HttpCall& call);

  ServerContext& context_;
  RequestDispatcher dispatcher_;
};

// "a%20b" -> "a b"; nullopt for a broken escape.
std::optional<std::string> percent_decode(std::string_view text);

}  // namespace flocke::server
