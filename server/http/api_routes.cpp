// The route table and what surrounds it: who calls, the JSON in and out, the errors.
#include "server/http/api_routes.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <functional>
#include <map>

#include "server/http/json_wire.h"
#include "server/log_text.h"

#include <spdlog/spdlog.h>

namespace flocke::server {
namespace {

using Clock = std::chrono::steady_clock;

struct RouteArgs {
  std::vector<std::string> params;  // the {} segments of the path, decoded
  std::map<std::string, std::string> query;
  const std::string& body;

  const std::string& param(std::size_t i) const { return params.at(i); }
  std::string text(const std::string& key) const {
    const auto it = query.find(key);
    return it == query.end() ? std::string() : it->second;
  }
};

Error bad(const std::string& message) { return Error(ErrorKind::kInvalidArgument, message); }

std::int64_t id_of(const std::string& text, const char* what) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value <= 0)
    throw bad(std::string("'") + log_text(text) + "' is not a " + what + " id (a number from 1)");
  return value;
}

std::uint64_t number_of(const RouteArgs& a, const std::string& key, std::uint64_t fallback) {
  const std::string text = a.text(key);
  if (text.empty()) return fallback;
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw bad("?" + key + "= must be a whole number, not '" + log_text(text) + "'");
  return value;
}

std::uint32_t limit_of(const RouteArgs& a, const std::string& key) {
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(number_of(a, key, 0), UINT32_MAX));
}

bool flag_of(const RouteArgs& a, const std::string& key) {
  const std::string text = a.text(key);
  if (text.empty() || text == "false" || text == "0") return false;
  if (text == "true" || text == "1") return true;
  throw bad("?" + key + "= is true or false, not '" + log_text(text) + "'");
}

// The body as the request message `M` of a route, with the brain its path names.
template <class M>
M body_as(const RouteArgs& a) {
  M message;
  parse_json(a.body, message);
  return message;
}

struct Route {
  const char* method;
  const char* pattern;  // "{}" stands for one path segment
  std::vector<std::string> query_keys;
  std::function<proto::Request(const RouteArgs&)> make;
};

// Every route of /api/v1, in one list.
const std::vector<Route>& routes() {
  using Q = proto::Request;
  static const std::vector<Route> table = {
      {"GET",
       "/api/v1/server",
       {},
       [](const RouteArgs&) {
         Q q;
         q.mutable_server_status();
         return q;
       }},
      {"GET",
       "/api/v1/robots",
       {},
       [](const RouteArgs&) {
         Q q;
         q.mutable_list_robots();
         return q;
       }},
      {"GET",
       "/api/v1/principals",
       {},
       [](const RouteArgs&) {
         Q q;
         q.mutable_list_principals();
         return q;
       }},

      {"GET",
       "/api/v1/brains",
       {},
       [](const RouteArgs&) {
         Q q;
         q.mutable_list_brains();
         return q;
       }},
      {"POST",
       "/api/v1/brains",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_create_brain() = body_as<proto::CreateBrain>(a);
         return q;
       }},
      {"GET",
       "/api/v1/brains/{}",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_show_brain()->set_name(a.param(0));
         return q;
       }},
      {"DELETE",
       "/api/v1/brains/{}",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_delete_brain()->set_name(a.param(0));
         return q;
       }},
      {"GET",
       "/api/v1/brains/{}/versions",
       {"limit"},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_brain_log()->set_brain(a.param(0));
         q.mutable_brain_log()->set_limit(limit_of(a, "limit"));
         return q;
       }},
      {"GET",
       "/api/v1/brains/{}/reflog",
       {"ref"},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_ref_log()->set_brain(a.param(0));
         q.mutable_ref_log()->set_ref(a.text("ref"));
         return q;
       }},
      {"GET",
       "/api/v1/brains/{}/diff",
       {"from", "to"},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_diff()->set_brain(a.param(0));
         q.mutable_diff()->set_from(a.text("from"));
         q.mutable_diff()->set_to(a.text("to"));
         return q;
       }},
      {"POST",
       "/api/v1/brains/{}/tag",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_tag() = body_as<proto::TagRequest>(a);
         q.mutable_tag()->set_brain(a.param(0));
         return q;
       }},
      {"POST",
       "/api/v1/brains/{}/rollback",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_rollback() = body_as<proto::RollbackRequest>(a);
         q.mutable_rollback()->set_brain(a.param(0));
         return q;
       }},
      {"POST",
       "/api/v1/brains/{}/undo",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_undo() = body_as<proto::RefRequest>(a);
         q.mutable_undo()->set_brain(a.param(0));
         return q;
       }},

      {"GET",
       "/api/v1/sessions",
       {"brain", "robot", "live_only", "limit"},
       [](const RouteArgs& a) {
         Q q;
         auto* r = q.mutable_list_sessions();
         r->set_brain(a.text("brain"));
         r->set_robot(a.text("robot"));
         r->set_live_only(flag_of(a, "live_only"));
         r->set_limit(limit_of(a, "limit"));
         return q;
       }},
      {"GET",
       "/api/v1/sessions/{}",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_show_session()->set_session_id(id_of(a.param(0), "session"));
         return q;
       }},
      {"GET",
       "/api/v1/sessions/{}/series",
       {"buckets", "columns"},
       [](const RouteArgs& a) {
         Q q;
         auto* r = q.mutable_read_series();
         r->set_session_id(id_of(a.param(0), "session"));
         r->set_buckets(limit_of(a, "buckets"));
         const std::string columns = a.text("columns");
         for (std::size_t from = 0; from < columns.size();) {
           const std::size_t comma = std::min(columns.find(',', from), columns.size());
           if (comma > from) r->add_columns(columns.substr(from, comma - from));
           from = comma + 1;
         }
         return q;
       }},
      {"GET",
       "/api/v1/sessions/{}/frames",
       {"from", "limit"},
       [](const RouteArgs& a) {
         Q q;
         auto* r = q.mutable_read_frames();
         r->set_session_id(id_of(a.param(0), "session"));
         r->set_from_sequence(number_of(a, "from", 0));
         r->set_limit(limit_of(a, "limit"));
         return q;
       }},
      {"POST",
       "/api/v1/sessions/{}/replay",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_replay_session()->set_session_id(id_of(a.param(0), "session"));
         return q;
       }},
      {"POST",
       "/api/v1/sessions/{}/stop",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_stop_session() = body_as<proto::StopSession>(a);
         q.mutable_stop_session()->set_session_id(id_of(a.param(0), "session"));
         return q;
       }},

      {"GET",
       "/api/v1/jobs",
       {},
       [](const RouteArgs&) {
         Q q;
         q.mutable_list_jobs();
         return q;
       }},
      {"POST",
       "/api/v1/jobs",
       {},
       [](const RouteArgs& a) {
         Q q;
         *q.mutable_submit_job() = body_as<proto::SubmitJob>(a);
         return q;
       }},
      {"GET",
       "/api/v1/jobs/{}",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_show_job()->set_job_id(id_of(a.param(0), "job"));
         return q;
       }},
      {"POST",
       "/api/v1/jobs/{}/cancel",
       {},
       [](const RouteArgs& a) {
         Q q;
         q.mutable_cancel_job()->set_job_id(id_of(a.param(0), "job"));
         return q;
       }},
  };
  return table;
}

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> out;
  std::size_t from = 1;  // past the leading '/'
  while (from <= path.size()) {
    const std::size_t slash = std::min(path.find('/', from), path.size());
    out.emplace_back(path.substr(from, slash - from));
    from = slash + 1;
  }
  return out;
}

// The {} segments of `path` if it matches `pattern`.
std::optional<std::vector<std::string>> match(const char* pattern,
                                              const std::vector<std::string>& segments) {
  const std::vector<std::string> want = split_path(pattern);
  if (want.size() != segments.size()) return std::nullopt;
  std::vector<std::string> params;
  for (std::size_t i = 0; i < want.size(); ++i) {
    if (want[i] == "{}") {
      auto decoded = percent_decode(segments[i]);
      if (!decoded || decoded->empty()) return std::nullopt;
      params.push_back(std::move(*decoded));
    } else if (want[i] != segments[i]) {
      return std::nullopt;
    }
  }
  return params;
}

std::map<std::string, std::string> parse_query(std::string_view query) {
  std::map<std::string, std::string> out;
  std::size_t from = 0;
  while (from < query.size()) {
    const std::size_t amp = std::min(query.find('&', from), query.size());
    const std::string_view pair = query.substr(from, amp - from);
    from = amp + 1;
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    auto key = percent_decode(pair.substr(0, eq));
    auto value = percent_decode(eq == std::string_view::npos ? "" : pair.substr(eq + 1));
    if (!key || !value) throw bad("the query has a broken %-escape");
    out[std::move(*key)] = std::move(*value);
  }
  return out;
}

HttpAnswer json_answer(int status, std::string body) {
  HttpAnswer answer;
  answer.status = status;
  answer.body = std::move(body);
  return answer;
}

HttpAnswer error_answer(const Error& e) {
  return json_answer(http_status_of(e.kind()), error_json(e.kind(), e.what()));
}

std::string cookie_value(const std::string& header, const std::string& name) {
  std::size_t from = 0;
  while (from < header.size()) {
    const std::size_t semi = std::min(header.find(';', from), header.size());
    std::string_view pair(header.data() + from, semi - from);
    from = semi + 1;
    while (!pair.empty() && pair.front() == ' ') pair.remove_prefix(1);
    if (pair.size() > name.size() && pair.substr(0, name.size()) == name &&
        pair[name.size()] == '=')
      return std::string(pair.substr(name.size() + 1));
  }
  return {};
}

std::string me_json(const WebSession& s) {
  return nlohmann::json{{"logged_in", true},
                        {"name", s.caller.name},
                        {"role", std::string(storage::role_name(s.caller.role))},
                        {"csrf", s.csrf}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string session_cookie(const std::string& value, bool expire) {
  return std::string(ApiRoutes::kCookieName) + "=" + value + "; HttpOnly; SameSite=Strict; Path=/" +
         (expire ? "; Max-Age=0" : "");
}

}  // namespace

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '+') {
      out += ' ';
    } else if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      int value = 0;
      const auto [end, ec] = std::from_chars(text.data() + i + 1, text.data() + i + 3, value, 16);
      if (ec != std::errc() || end != text.data() + i + 3) return std::nullopt;
      out += static_cast<char>(value);
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

ApiRoutes::ApiRoutes(ServerContext& context) : context_(context), dispatcher_(context) {}

bool ApiRoutes::presents_token(const HttpCall& call) {
  return !call.authorization.empty() ||
         (call.method == "POST" && call.target.rfind("/api/v1/login", 0) == 0);
}

std::optional<WebSession> ApiRoutes::session_of_cookie(const std::string& cookie) {
  const std::string id = cookie_value(cookie, kCookieName);
  if (id.empty()) return std::nullopt;
  return context_.web_sessions.find(id, Clock::now());
}

Caller ApiRoutes::caller_of(const HttpCall& call) {
  if (!call.authorization.empty()) {
    constexpr std::string_view kBearer = "Bearer ";
    if (call.authorization.rfind(kBearer, 0) != 0)
      throw Error(ErrorKind::kUnauthenticated, "Authorization must be 'Bearer TOKEN'");
    try {
      Caller caller = dispatcher_.authenticate_token(call.authorization.substr(kBearer.size()));
      context_.logins.succeeded(call.address);
      return caller;
    } catch (const Error& e) {
      if (e.kind() == ErrorKind::kUnauthenticated)
        context_.logins.failed(call.address, Clock::now());
      context_.metrics.failed_logins.fetch_add(1, std::memory_order_relaxed);
      throw;
    }
  }
  const auto session = session_of_cookie(call.cookie);
  if (!session)
    throw Error(ErrorKind::kUnauthenticated, "not logged in (POST /api/v1/login with a token)");
  if (call.method != "GET" && !same_secret(call.csrf, session->csrf))
    throw Error(ErrorKind::kPermissionDenied,
                "a change needs the X-CSRF-Token header of this login (GET /api/v1/me)");
  return session->caller;
}

HttpAnswer ApiRoutes::login(const HttpCall& call) {
  nlohmann::json body;
  try {
    body = nlohmann::json::parse(call.body);
  } catch (const nlohmann::json::exception&) {
    throw bad("log in with a JSON body {\"token\": \"...\"}");
  }
  if (!body.is_object() || !body.contains("token") || !body["token"].is_string())
    throw bad("log in with a JSON body {\"token\": \"...\"}");
  Caller caller;
  try {
    caller = dispatcher_.authenticate_token(body["token"].get<std::string>());
  } catch (const Error& e) {
    context_.metrics.failed_logins.fetch_add(1, std::memory_order_relaxed);
    if (context_.logins.failed(call.address, Clock::now()).log_this)
      spdlog::info("{}: dashboard login refused: {}", call.address, e.what());
    throw;
  }
  context_.logins.succeeded(call.address);
  const auto [id, session] = context_.web_sessions.open(caller, Clock::now());
  HttpAnswer answer = json_answer(200, me_json(session));
  answer.headers.emplace_back("Set-Cookie", session_cookie(id, false));
  return answer;
}

HttpAnswer ApiRoutes::logout(const HttpCall& call) {
  const std::string id = cookie_value(call.cookie, kCookieName);
  const auto session = context_.web_sessions.find(id, Clock::now());
  if (session && !same_secret(call.csrf, session->csrf))
    throw Error(ErrorKind::kPermissionDenied, "log out needs the X-CSRF-Token header");
  if (session) context_.web_sessions.close(id);
  HttpAnswer answer = json_answer(200, "{}");
  answer.headers.emplace_back("Set-Cookie", session_cookie("", true));
  return answer;
}

HttpAnswer ApiRoutes::me(const HttpCall& call) {
  const auto session = session_of_cookie(call.cookie);
  // Not an error: the dashboard asks this first, and shows its login form.
  if (!session) return json_answer(200, R"({"logged_in":false,"name":"","role":"","csrf":""})");
  return json_answer(200, me_json(*session));
}

HttpAnswer ApiRoutes::answer(const HttpCall& call) {
  try {
    const std::size_t question = call.target.find('?');
    const std::string path = call.target.substr(0, question);
    const std::string query = question == std::string::npos ? "" : call.target.substr(question + 1);
    if (path == "/api/v1/login" && call.method == "POST") return login(call);
    if (path == "/api/v1/logout" && call.method == "POST") return logout(call);
    if (path == "/api/v1/me" && call.method == "GET") return me(call);

    const std::vector<std::string> segments = split_path(path);
    std::vector<std::string> allowed;
    for (const Route& route : routes()) {
      auto params = match(route.pattern, segments);
      if (!params) continue;
      if (call.method != route.method) {
        allowed.emplace_back(route.method);
        continue;
      }
      RouteArgs args{std::move(*params), parse_query(query), call.body};
      for (const auto& [key, value] : args.query) {
        if (std::find(route.query_keys.begin(), route.query_keys.end(), key) ==
            route.query_keys.end()) {
          std::string known;
          for (const auto& k : route.query_keys) known += (known.empty() ? "" : ", ") + k;
          throw bad("?" + log_text(key) + "= is not a parameter of " + route.pattern +
                    (known.empty() ? " (it takes none)" : " (it takes " + known + ")"));
        }
      }
      const Caller caller = caller_of(call);
      const proto::Request request = route.make(args);
      const proto::Response response = dispatcher_.handle(caller, request, RequestOrigin{});
      return json_answer(200, response_json(response));
    }
    if (!allowed.empty()) {
      std::string methods;
      for (const auto& m : allowed) methods += (methods.empty() ? "" : ", ") + m;
      HttpAnswer answer = json_answer(
          405, error_json(ErrorKind::kInvalidArgument,
                          path + " takes " + methods + ", not " + log_text(call.method)));
      answer.headers.emplace_back("Allow", methods);
      return answer;
    }
    return json_answer(
        404, error_json(ErrorKind::kNotFound, "no API route " + log_text(path) +
                                                  " (see server/README.md, \"The HTTP API\")"));
  } catch (const Error& e) {
    return error_answer(e);
  } catch (const std::exception& e) {
    return error_answer(Error(ErrorKind::kIo, std::string("inside the server: ") + e.what()));
  }
}

}  // namespace flocke::server
