// The HTTP port's JSON API (/api/v1) and its live WebSocket, against a real server: the
// same answers and role checks as the wire, dashboard logins (cookie, CSRF, logout),
// bad input refused with a message, the series a chart draws, the fleet.
#include <nlohmann/json.hpp>

#include <thread>

#include "http_client.h"
#include "server_fixture.h"
#include "server_probes.h"

namespace flocke {
namespace {

using nlohmann::json;
using testing::http_request;
using testing::HttpReply;

class HttpApi : public testing::ServerTest {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "http_request_timeout_s = 2\nhttp_max_body_bytes = 65536\n";
    return {"--config", config.string()};
  }
  unsigned port() const { return server_->http_port(); }
  // A bare TCP connection to the HTTP port, for requests no client library would send.
  int raw_connection() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<std::uint16_t>(port()));
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd);
      return -1;
    }
    return fd;
  }
  HttpReply get(const std::string& target, const std::string& token) {
    return http_request(port(), "GET", target, "", {{"Authorization", "Bearer " + token}});
  }
  HttpReply post(const std::string& target, const std::string& body, const std::string& token) {
    return http_request(port(), "POST", target, body, {{"Authorization", "Bearer " + token}});
  }
  struct Login {
    std::string cookie;  // "flocke_session=..."
    std::string csrf;
  };
  Login login(const std::string& token) {
    const HttpReply r =
        http_request(port(), "POST", "/api/v1/login", json{{"token", token}}.dump());
    EXPECT_EQ(r.status, 200) << r.body;
    const std::string set = r.header("Set-Cookie");
    return Login{set.substr(0, set.find(';')), json::parse(r.body).value("csrf", "")};
  }
  HttpReply with_cookie(const std::string& method, const std::string& target, const Login& l,
                        const std::string& body = "", bool send_csrf = true) {
    std::map<std::string, std::string> headers = {{"Cookie", l.cookie}};
    if (send_csrf) headers["X-CSRF-Token"] = l.csrf;
    return http_request(port(), method, target, body, headers);
  }
  // Streams `frames` frames whose competence is i / 1000 (and a spike of 5 at `spike`).
  std::int64_t stream_session(int frames, int spike = -1) {
    auto stream = start_robot_stream(100);
    for (int i = 0; i < frames; ++i) {
      proto::Frame f;
      f.set_sequence(static_cast<std::uint64_t>(i));
      f.set_time_s(0.02 * (i + 1));
      f.set_competence(i == spike ? 5.0f : static_cast<float>(i) / 1000.0f);
      f.set_x_m(0.01f * static_cast<float>(i));
      for (int j = 0; j < 12; ++j) f.add_command(0.001f * static_cast<float>(i + j));
      stream->add(f);
    }
    const std::int64_t id = stream->id();
    stream->abandon("test over", std::chrono::seconds(20));  // every frame stored first
    return id;
  }
};

TEST_F(HttpApi, AnswersWithTheWiresHandlersAndTheirJson) {
  const std::string head = create_brain("rex");
  const HttpReply r = get("/api/v1/brains/rex", server_->admin_token());
  ASSERT_EQ(r.status, 200) << r.body;
  EXPECT_EQ(r.header("Content-Type"), "application/json");
  const json brain = json::parse(r.body);
  EXPECT_EQ(brain["name"], "rex");
  EXPECT_EQ(brain["head"]["id"], head);
  EXPECT_EQ(brain["refs"]["head"], head);
  const json versions =
      json::parse(get("/api/v1/brains/rex/versions", server_->admin_token()).body);
  ASSERT_EQ(versions["versions"].size(), 1u);
  EXPECT_EQ(versions["versions"][0]["message"], "created");
}

TEST_F(HttpApi, NothingAnswersWithoutACaller) {
  create_brain("rex");
  for (const char* target : {"/api/v1/brains", "/api/v1/brains/rex", "/api/v1/server",
                             "/api/v1/robots", "/api/v1/jobs", "/api/v1/sessions"}) {
    const HttpReply r = http_request(port(), "GET", target);
    EXPECT_EQ(r.status, 401) << target;
    EXPECT_EQ(json::parse(r.body)["error"]["kind"], "unauthenticated") << target;
  }
  EXPECT_EQ(get("/api/v1/brains", std::string(64, 'a')).status, 401);
}

TEST_F(HttpApi, ALoginIsAnHttpOnlyStrictCookieThatLogOutCloses) {
  const HttpReply r =
      http_request(port(), "POST", "/api/v1/login", json{{"token", server_->admin_token()}}.dump());
  ASSERT_EQ(r.status, 200);
  const std::string set = r.header("Set-Cookie");
  EXPECT_NE(set.find("HttpOnly"), std::string::npos);
  EXPECT_NE(set.find("SameSite=Strict"), std::string::npos);
  EXPECT_EQ(set.find(server_->admin_token()), std::string::npos) << "the token is not the cookie";
  EXPECT_EQ(r.body.find(server_->admin_token()), std::string::npos);
  const Login l = login(server_->admin_token());
  EXPECT_EQ(json::parse(with_cookie("GET", "/api/v1/me", l).body)["name"], "admin");
  EXPECT_EQ(with_cookie("GET", "/api/v1/brains", l).status, 200);

  EXPECT_EQ(with_cookie("POST", "/api/v1/logout", l).status, 200);
  EXPECT_EQ(with_cookie("GET", "/api/v1/brains", l).status, 401);
  EXPECT_EQ(json::parse(with_cookie("GET", "/api/v1/me", l).body)["logged_in"], false);
  EXPECT_EQ(server_->log().find(server_->admin_token()), std::string::npos);
}

TEST_F(HttpApi, ChangesWithACookieNeedItsCsrfToken) {
  create_brain("rex");
  const Login l = login(server_->admin_token());
  const std::string tag = json{{"tag", "best"}}.dump();
  const HttpReply forged = with_cookie("POST", "/api/v1/brains/rex/tag", l, tag, false);
  EXPECT_EQ(forged.status, 403);
  EXPECT_NE(forged.body.find("X-CSRF-Token"), std::string::npos);
  EXPECT_EQ(
      json::parse(get("/api/v1/brains/rex", server_->admin_token()).body)["refs"].count("best"),
      0u);
  EXPECT_EQ(with_cookie("POST", "/api/v1/brains/rex/tag", l, tag).status, 200);
  EXPECT_EQ(
      json::parse(get("/api/v1/brains/rex", server_->admin_token()).body)["refs"].count("best"),
      1u);
}

TEST_F(HttpApi, AViewersForgedAdminPostIsRefusedAndChangesNothing) {
  create_brain("rex");
  const Login viewer = login(add_principal("watcher", "user", "viewer"));
  const std::string before = get("/api/v1/brains/rex", server_->admin_token()).body;
  for (const auto& [target, body] : std::vector<std::pair<std::string, std::string>>{
           {"/api/v1/brains/rex/tag", R"({"tag":"evil"})"},
           {"/api/v1/brains/rex/rollback", R"({"target":"head"})"},
           {"/api/v1/brains/rex/undo", "{}"},
           {"/api/v1/jobs", R"({"brain":"rex","steps":"100"})"},
           {"/api/v1/brains", R"({"name":"other","body":"freenove"})"}}) {
    const HttpReply r = with_cookie("POST", target, viewer, body);
    EXPECT_EQ(r.status, 403) << target << ": " << r.body;
    EXPECT_EQ(json::parse(r.body)["error"]["kind"], "permission_denied");
  }
  EXPECT_EQ(with_cookie("DELETE", "/api/v1/brains/rex", viewer).status, 403);
  EXPECT_EQ(get("/api/v1/brains/rex", server_->admin_token()).body, before);
  EXPECT_EQ(json::parse(get("/api/v1/jobs", server_->admin_token()).body)["jobs"].size(), 0u);
}

TEST_F(HttpApi, ARobotReachesOnlyItsGrantedBrains) {
  create_brain("rex");
  create_brain("other");
  const std::string robot = add_robot("dog-1", {"rex"});
  const json brains = json::parse(get("/api/v1/brains", robot).body);
  ASSERT_EQ(brains["brains"].size(), 1u);
  EXPECT_EQ(brains["brains"][0]["name"], "rex");
  EXPECT_EQ(get("/api/v1/brains/other", robot).status, 403);
  EXPECT_EQ(get("/api/v1/robots", robot).status, 403);
}

TEST_F(HttpApi, BadInputGetsAStatusAndASentenceAPersonCanActOn) {
  create_brain("rex");
  const std::string admin = server_->admin_token();
  const HttpReply unknown = get("/api/v1/nothing", admin);
  EXPECT_EQ(unknown.status, 404);
  EXPECT_EQ(json::parse(unknown.body)["error"]["kind"], "not_found");
  EXPECT_EQ(get("/api/v1/brains/nobody", admin).status, 404);
  EXPECT_EQ(http_request(port(), "GET", "/no/such/page").status, 404);

  const HttpReply broken = post("/api/v1/brains/rex/tag", "{\"tag\": ", admin);
  EXPECT_EQ(broken.status, 400);
  EXPECT_NE(json::parse(broken.body)["error"]["message"].get<std::string>().find("TagRequest"),
            std::string::npos);
  const HttpReply wrong_field = post("/api/v1/brains/rex/tag", R"({"tagg":"x"})", admin);
  EXPECT_EQ(wrong_field.status, 400);
  EXPECT_NE(wrong_field.body.find("tagg"), std::string::npos);
  EXPECT_EQ(get("/api/v1/sessions/abc", admin).status, 400);
  EXPECT_EQ(get("/api/v1/sessions/-3", admin).status, 400);
  const HttpReply param = get("/api/v1/sessions?limt=3", admin);
  EXPECT_EQ(param.status, 400);
  EXPECT_NE(param.body.find("limit"), std::string::npos) << "names what it takes";
  EXPECT_EQ(get("/api/v1/sessions?live_only=maybe", admin).status, 400);
  const HttpReply method =
      http_request(port(), "PUT", "/api/v1/brains/rex", "", {{"Authorization", "Bearer " + admin}});
  EXPECT_EQ(method.status, 405);
  EXPECT_NE(method.header("Allow").find("GET"), std::string::npos);
  EXPECT_EQ(get("/api/v1/brains/re%zz", admin).status, 404);
  const HttpReply nan = post("/api/v1/jobs", R"({"brain":"rex","steps":"NaN"})", admin);
  EXPECT_EQ(nan.status, 400) << nan.body;
}

TEST_F(HttpApi, ABodyOverItsCapIsRefusedBeforeItIsSent) {
  // Only the headers go: the answer comes without the announced body ever arriving.
  const int fd = raw_connection();
  ASSERT_GE(fd, 0);
  const std::string head =
      "POST /api/v1/login HTTP/1.1\r\nHost: x\r\nContent-Length: 100000000\r\n\r\n";
  ::send(fd, head.data(), head.size(), MSG_NOSIGNAL);
  std::string reply;
  char buffer[4096];
  for (ssize_t n; (n = ::recv(fd, buffer, sizeof buffer, 0)) > 0;)
    reply.append(buffer, static_cast<std::size_t>(n));
  ::close(fd);
  EXPECT_EQ(reply.rfind("HTTP/1.1 413", 0), 0u) << reply;
  EXPECT_NE(reply.find("http_max_body_bytes"), std::string::npos);
}

TEST_F(HttpApi, AClientThatSendsHalfARequestIsClosedAfterTheTimeout) {
  const int fd = raw_connection();
  ASSERT_GE(fd, 0);
  const std::string half = "GET /api/v1/brains HTTP/1.1\r\nHost: x\r\n";
  ::send(fd, half.data(), half.size(), MSG_NOSIGNAL);
  const auto start = std::chrono::steady_clock::now();
  char buffer[256];
  while (::recv(fd, buffer, sizeof buffer, 0) > 0) {
  }
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ::close(fd);
  EXPECT_GE(waited_s, 1.5);
  EXPECT_LT(waited_s, 6.0) << "http_request_timeout_s = 2";
}

TEST_F(HttpApi, ASeriesOfAShortSessionHoldsEachStoredFrame) {
  const std::int64_t id = stream_session(300);
  const HttpReply r = get("/api/v1/sessions/" + std::to_string(id) +
                              "/series?buckets=1000&columns=competence,x_m,command%5B3%5D",
                          server_->admin_token());
  ASSERT_EQ(r.status, 200) << r.body;
  const json series = json::parse(r.body);
  EXPECT_EQ(series["frame_count"], "300");
  EXPECT_EQ(series["frames_per_bucket"], "1");
  ASSERT_EQ(series["columns"].size(), 3u);
  EXPECT_EQ(series["columns"][2]["name"], "command[3]");
  // Read back through the wire's ReadFrames: the chart's numbers are the stored frames'.
  proto::Request read;
  read.mutable_read_frames()->set_session_id(id);
  const proto::FrameBatch stored = admin_->call(read).frames();
  ASSERT_EQ(stored.frames_size(), 300);
  for (int i = 0; i < 300; i += 37) {
    EXPECT_EQ(series["columns"][0]["min"][i].get<float>(), stored.frames(i).competence());
    EXPECT_EQ(series["columns"][0]["max"][i].get<float>(), stored.frames(i).competence());
    EXPECT_EQ(series["columns"][1]["first"][i].get<float>(), stored.frames(i).x_m());
    EXPECT_EQ(series["columns"][2]["first"][i].get<float>(), stored.frames(i).command(3));
    EXPECT_EQ(series["time_s"][i].get<double>(), stored.frames(i).time_s());
  }
}

TEST_F(HttpApi, ALongSessionIsThinnedButKeepsItsSpike) {
  const std::int64_t id = stream_session(5000, 2345);
  const json series = json::parse(
      get("/api/v1/sessions/" + std::to_string(id) + "/series?buckets=100&columns=competence",
          server_->admin_token())
          .body);
  EXPECT_EQ(series["frames_per_bucket"], "50");
  const auto& c = series["columns"][0];
  ASSERT_EQ(c["max"].size(), 100u);
  EXPECT_EQ(c["max"][2345 / 50].get<float>(), 5.0f) << "a one-frame spike survives thinning";
  EXPECT_FLOAT_EQ(c["min"][10].get<float>(), 0.5f) << "bucket 10 starts at frame 500";
  EXPECT_FLOAT_EQ(c["max"][10].get<float>(), 0.549f);
  EXPECT_EQ(series["first_sequence"][10], "500");
  EXPECT_EQ(
      get("/api/v1/sessions/" + std::to_string(id) + "/series?columns=nope", server_->admin_token())
          .status,
      400);
  EXPECT_EQ(get("/api/v1/sessions/" + std::to_string(id) + "/series?buckets=99999",
                server_->admin_token())
                .status,
            400);
}

TEST_F(HttpApi, ReplayOnTheServerFindsARealSessionBitExact) {
  create_brain("rex");
  const auto token_file = dir_ / "robot.token";
  std::ofstream(token_file) << add_robot("dog-1", {"rex"});
  std::filesystem::permissions(
      token_file, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const auto robot = testing::run_command(
      {FLOCKE_ROBOT_BINARY, "--server", server_->address(), "--token-file", token_file.string(),
       "--brain", "rex", "--backend", "synthetic", "--steps", "300", "--rate", "0", "--quiet",
       "--spool", (dir_ / "spool").string()},
      dir_);
  ASSERT_EQ(robot.status, 0) << robot.err;
  const json sessions = json::parse(get("/api/v1/sessions", server_->admin_token()).body);
  ASSERT_EQ(sessions["sessions"].size(), 1u);
  const std::string id = sessions["sessions"][0]["id"];
  const HttpReply r = post("/api/v1/sessions/" + id + "/replay", "{}", server_->admin_token());
  ASSERT_EQ(r.status, 200) << r.body;
  const json verdict = json::parse(r.body);
  EXPECT_EQ(verdict["frames"], "300");
  EXPECT_EQ(verdict["bit_exact"], true) << verdict["message"];
  EXPECT_EQ(verdict["end_state"], "matches");
}

TEST_F(HttpApi, ReplayRefusesALiveSessionAndOneWithoutItsInputs) {
  auto stream = start_robot_stream(10);
  const std::string id = std::to_string(stream->id());
  const HttpReply live = post("/api/v1/sessions/" + id + "/replay", "{}", server_->admin_token());
  EXPECT_EQ(live.status, 400);
  EXPECT_NE(live.body.find("still live"), std::string::npos);
  proto::Frame f;  // no sensors recorded: nothing to replay from
  f.set_sequence(0);
  f.set_time_s(0.02);
  stream->add(f);
  stream->abandon("test over", std::chrono::seconds(20));
  const HttpReply bare = post("/api/v1/sessions/" + id + "/replay", "{}", server_->admin_token());
  EXPECT_EQ(bare.status, 400) << bare.body;
  EXPECT_NE(bare.body.find("cannot"), std::string::npos) << bare.body;
}

TEST_F(HttpApi, TheFleetShowsAConnectedRobotAndItsLiveFigures) {
  auto stream = start_robot_stream(1);
  proto::Frame f;
  f.set_sequence(0);
  f.set_time_s(0.02);
  f.set_competence(0.625f);
  f.set_cpg_weight(0.25f);
  f.set_actor_share(0.75f);
  stream->add(f);
  json robot;
  for (int tries = 0; tries < 100; ++tries) {
    const json fleet = json::parse(get("/api/v1/robots", server_->admin_token()).body);
    ASSERT_EQ(fleet["robots"].size(), 1u);
    robot = fleet["robots"][0];
    if (robot["competence"].get<float>() == 0.625f) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(robot["name"], "dog-1");
  EXPECT_EQ(robot["online"], true);
  EXPECT_EQ(robot["session_id"], std::to_string(stream->id()));
  EXPECT_EQ(robot["brain"], "rex");
  EXPECT_EQ(robot["cpg_weight"].get<float>(), 0.25f);
  EXPECT_EQ(robot["actor_share"].get<float>(), 0.75f);
  EXPECT_GT(std::stoll(robot["last_seen_unix_ms"].get<std::string>()), 0);
}

TEST_F(HttpApi, TheLiveSocketSendsFleetEventsAndAWatchedSessionsFrames) {
  create_brain("rex");
  const Login l = login(server_->admin_token());
  testing::LiveClient live(port(), l.cookie);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // subscribed
  client::SessionOptions o;
  o.connect = options(add_robot("dog-1", {"rex"}));
  o.brain = "rex";
  o.spool_dir = dir_ / "spool";
  o.frames_per_batch = 1;
  auto stream = client::SessionStream::start(o);
  bool saw_start = false;
  for (int i = 0; i < 10 && !saw_start; ++i) {
    const std::string m = live.next(std::chrono::seconds(5));
    ASSERT_FALSE(m.empty());
    const json message = json::parse(m);
    saw_start = message.contains("fleet") && message["fleet"]["kind"] == "session_started" &&
                message["fleet"]["session_id"] == std::to_string(stream->id());
  }
  EXPECT_TRUE(saw_start);

  live.send(json{{"watch_session", std::to_string(stream->id())}}.dump());
  json watching = json::parse(live.next(std::chrono::seconds(5)));
  while (!watching.contains("watching")) watching = json::parse(live.next(std::chrono::seconds(5)));
  proto::Frame f;
  f.set_sequence(0);
  f.set_time_s(0.02);
  f.set_competence(0.375f);
  const auto sent = std::chrono::steady_clock::now();
  stream->add(f);
  json frames;
  for (int i = 0; i < 10 && !frames.contains("frames"); ++i)
    frames = json::parse(live.next(std::chrono::seconds(5)));
  const double latency_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(frames.contains("frames"));
  EXPECT_EQ(frames["frames"]["session_id"], std::to_string(stream->id()));
  EXPECT_EQ(frames["frames"]["frames"][0]["competence"].get<float>(), 0.375f);
  EXPECT_LT(latency_s, 1.0);
}

TEST_F(HttpApi, TheRobotIsToldWhileSomebodyWatchesSoItSendsSpikesOnlyThen) {
  auto stream = start_robot_stream(1);
  const auto wait_for = [&](bool watched) {
    for (int i = 0; i < 200 && stream->watched() != watched; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return stream->watched() == watched;
  };
  EXPECT_FALSE(stream->watched());
  const Login l = login(server_->admin_token());
  {
    testing::LiveClient live(port(), l.cookie);
    live.send(json{{"watch_session", std::to_string(stream->id())}}.dump());
    EXPECT_TRUE(wait_for(true)) << "a watcher came";
    live.send(json{{"unwatch_session", std::to_string(stream->id())}}.dump());
    EXPECT_TRUE(wait_for(false)) << "it went";
    live.send(json{{"watch_session", std::to_string(stream->id())}}.dump());
    EXPECT_TRUE(wait_for(true));
  }
  // A closed browser is noticed at the next frame published.
  proto::Frame f;
  for (std::uint64_t i = 0; i < 20 && stream->watched(); ++i) {
    f.set_sequence(i);
    f.set_time_s(0.02 * static_cast<double>(i + 1));
    stream->add(f);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_FALSE(stream->watched()) << "the closed socket's watch ended";
}

TEST_F(HttpApi, TheLiveSocketRefusesAnotherOriginAndNoLogin) {
  const Login l = login(server_->admin_token());
  EXPECT_THROW(testing::LiveClient(port(), l.cookie, "http://evil.example"), std::exception);
  EXPECT_THROW(testing::LiveClient(port(), "flocke_session=" + std::string(64, '0')),
               std::exception);
}

TEST_F(HttpApi, PagesAreCompiledInWithAPolicyThatRunsOnlyTheirOwnScripts) {
  const HttpReply page = http_request(port(), "GET", "/");
  ASSERT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("<html"), std::string::npos);
  const std::string csp = page.header("Content-Security-Policy");
  EXPECT_NE(csp.find("script-src 'self'"), std::string::npos);
  EXPECT_EQ(csp.find("unsafe"), std::string::npos);
  const HttpReply chart = http_request(port(), "GET", "/assets/chart.min.js");
  EXPECT_EQ(chart.status, 200);
  EXPECT_NE(chart.body.find("Chart"), std::string::npos);
  EXPECT_EQ(chart.header("Content-Type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(http_request(port(), "GET", "/assets/app.js").status, 200);
  EXPECT_EQ(http_request(port(), "GET", "/assets/nothing.js").status, 404);
}

}  // namespace
}  // namespace flocke
