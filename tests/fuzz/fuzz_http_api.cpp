// libFuzzer target for the HTTP API (server/http/api_routes.h): the bytes of one HTTP
// request as a browser or curl would send them, read by Beast's parser with the server's
// limits, then answered by ApiRoutes on a real store. Byte 0 picks who calls (mod 4:
// nobody, the admin's Bearer token, a logged-in viewer's cookie with its CSRF token, a
// robot's Bearer token); the harness sets those headers itself, since no input can guess
// a token. Findings: a crash, an ASan report, an exception out of answer(), a status the
// docs do not list, an answer that is not JSON, a 2xx for a viewer's change, a token in
// an answer to a request that did not carry it.
#include <google/protobuf/stubs/logging.h>
#include <stdlib.h>  // mkdtemp

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>
#include <string_view>

#include "server/http/api_routes.h"
#include "server/server_context.h"

namespace {

namespace http = boost::beast::http;
using flocke::server::Caller;
using flocke::storage::Role;

flocke::server::ServerContext* context = nullptr;  // leaked on purpose, as in the dispatcher's
flocke::server::ApiRoutes* api = nullptr;
std::filesystem::path data_dir;
std::string admin_token, robot_token, viewer_cookie, viewer_csrf;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_http_api: %s\n", what.c_str());
  std::abort();
}

// Whether `text` holds `secret`, found without memcmp or memmem: libFuzzer's hooks on those
// put their arguments in its dictionary, so a plain find() taught the fuzzer the tokens it
// was checking for, and it then sent a token split by an escaped byte ("7\xb7531…") that
// the 404's echo of the path joined again: a finding in the harness, not in the server.
bool holds_unseen(std::string_view text, std::string_view secret) {
  if (secret.empty() || text.size() < secret.size()) return false;
  for (std::size_t at = 0; at + secret.size() <= text.size(); ++at) {
    unsigned difference = 0;
    for (std::size_t i = 0; i < secret.size(); ++i)
      difference |= static_cast<unsigned char>(text[at + i]) ^ static_cast<unsigned char>(secret[i]);
    if (difference == 0) return true;
  }
  return false;
}

flocke::server::HttpAnswer must(flocke::server::HttpCall call) {
  call.address = "127.0.0.1";
  auto answer = api->answer(call);
  if (answer.status != 200) fail("setup " + call.target + ": " + answer.body);
  return answer;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);
  std::string dir = (std::filesystem::temp_directory_path() / "flocke-fuzz-http-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) fail("cannot make a temporary folder in " + dir);
  data_dir = dir;
  std::atexit([] { std::filesystem::remove_all(data_dir); });
  flocke::server::ServerConfig config;
  config.data_dir = data_dir;
  config.http.reset();
  context = new flocke::server::ServerContext(config, flocke::server::server_store_options());
  api = new flocke::server::ApiRoutes(*context);
  {
    auto reg = context->pool.acquire();
    admin_token = reg->accounts().add("admin", flocke::storage::PrincipalKind::kUser, Role::kAdmin);
    robot_token = reg->accounts().add("dog-1", flocke::storage::PrincipalKind::kRobot, Role::kRobot);
    reg->accounts().add("viewer-1", flocke::storage::PrincipalKind::kUser, Role::kViewer);
  }
  const std::string bearer = "Bearer " + admin_token;
  must({"POST", "/api/v1/brains", R"({"name":"rex","body":"freenove"})", "", bearer});
  {
    auto reg = context->pool.acquire();
    reg->accounts().grant("dog-1", "rex");
    const std::int64_t session =
        reg->sessions().start("rex", "dog-1", flocke::storage::SessionKind::kSim, "");
    flocke::proto::FrameBatch batch;
    for (int i = 0; i < 50; ++i) {
      auto* f = batch.add_frames();
      f->set_sequence(static_cast<std::uint64_t>(i));
      f->set_time_s(0.02 * (i + 1));
      f->set_competence(0.01f * static_cast<float>(i));
    }
    reg->sessions().append(session, batch);
  }
  // The viewer's login, through the API as a browser does it.
  auto reg_token = [] {
    auto reg = context->pool.acquire();
    return reg->accounts().rotate_token("viewer-1");
  }();
  const auto login = must({"POST", "/api/v1/login", R"({"token":")" + reg_token + R"("})"});
  for (const auto& [name, value] : login.headers)
    if (name == "Set-Cookie") viewer_cookie = value.substr(0, value.find(';'));
  viewer_csrf = nlohmann::json::parse(login.body)["csrf"];
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int who = data[0] % 4;
  http::request_parser<http::string_body> parser;
  parser.header_limit(16 * 1024);
  parser.body_limit(1u << 20);
  boost::beast::error_code ec;
  parser.eager(true);
  parser.put(boost::asio::buffer(data + 1, size - 1), ec);
  if (ec || !parser.is_done()) return 0;  // the server answers these 400/413 unread
  const auto& request = parser.get();

  flocke::server::HttpCall call;
  call.method = std::string(request.method_string());
  call.target = std::string(request.target());
  call.body = request.body();
  call.cookie = std::string(request[http::field::cookie]);
  call.authorization = std::string(request[http::field::authorization]);
  call.csrf = std::string(request["X-CSRF-Token"]);
  call.address = "10.0.0." + std::to_string(who);
  if (who == 1) call.authorization = "Bearer " + admin_token;
  if (who == 2) {
    call.cookie = viewer_cookie;
    call.csrf = viewer_csrf;
    call.authorization.clear();
  }
  if (who == 3) call.authorization = "Bearer " + robot_token;

  flocke::server::HttpAnswer answer;
  try {
    answer = api->answer(call);
  } catch (const std::exception& e) {
    fail(std::string("an exception escaped answer(): ") + e.what());
  }
  static const std::set<int> documented = {200, 400, 401, 403, 404, 405, 409, 413, 500, 503};
  if (!documented.count(answer.status)) fail("status " + std::to_string(answer.status));
  if (!nlohmann::json::accept(answer.body)) fail("an answer that is not JSON: " + answer.body);
  if (who == 2 && call.method != "GET" && answer.status < 300 &&
      call.target.rfind("/api/v1/log", 0) != 0)
    fail("a viewer's " + call.method + " " + call.target + " was answered " +
         std::to_string(answer.status));
  // A token the request did not carry itself (an error may echo the client's own path).
  const std::string_view sent(reinterpret_cast<const char*>(data), size);
  for (const std::string* token : {&admin_token, &robot_token}) {
    if (!holds_unseen(sent, *token) && holds_unseen(answer.body, *token))
      fail("a token in an answer to a request that did not hold it");
  }
  if (answer.status == 500) fail("a 500 for " + call.method + " " + call.target + ": " + answer.body);
  return 0;
}
