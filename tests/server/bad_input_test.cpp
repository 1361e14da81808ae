// Hostile peers: random bytes, cut-off frames, lying lengths, another protocol version,
// valid frames with nonsense in them, requests before Hello, requests above one's role.
// Each gets an error or a closed connection, and the server goes on serving the others.
#include <random>

#include "raw_client.h"
#include "server_fixture.h"

namespace flocke {
namespace {

using testing::RawClient;

class BadInput : public testing::ServerTest {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "idle_timeout_s = 3\nrequest_timeout_s = 2\nheartbeat_s = 1\n";
    return {"--config", config.string()};
  }
  // The server still answers a well-behaved client.
  void expect_still_serving() {
    auto c = connect(server_->admin_token());
    proto::Request r;
    r.mutable_list_brains();
    EXPECT_NO_THROW(c->call(r));
  }
  static proto::ErrorCode code_of(const std::optional<proto::Envelope>& e) {
    return e && e->has_error() ? e->error().code() : proto::ERROR_UNSPECIFIED;
  }
};

TEST_F(BadInput, RandomBytesGetTheConnectionClosedAndNothingElse) {
  std::mt19937 rng(7);
  for (int round = 0; round < 8; ++round) {
    RawClient raw(server_->port());
    std::string junk(static_cast<std::size_t>(1 + rng() % 4096), '\0');
    for (auto& c : junk) c = static_cast<char>(rng());
    junk[0] = 0;  // a length under the cap, so the body is awaited and must not parse
    raw.write_bytes(junk);
    // The server answers PROTOCOL and closes, or waits for the rest of a lying length
    // and closes at the request timeout.
    EXPECT_TRUE(raw.closed_by_server(std::chrono::seconds(5))) << "round " << round;
  }
  expect_still_serving();
}

TEST_F(BadInput, AnOversizedLengthIsRefusedBeforeAnyBodyIsRead) {
  RawClient raw(server_->port());
  raw.write_bytes(std::string("\xff\xff\xff\xff", 4));
  const auto reply = raw.read();
  EXPECT_EQ(code_of(reply), proto::TOO_LARGE);
  EXPECT_TRUE(raw.closed_by_server());
  expect_still_serving();
}

TEST_F(BadInput, ACutOffFrameIsClosedAtTheRequestTimeout) {
  RawClient raw(server_->port());
  raw.write_bytes(std::string("\x00\x00\x01\x00", 4) + "only part of it");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(raw.closed_by_server(std::chrono::seconds(10)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(8));
  RawClient header_only(server_->port());
  header_only.write_bytes(std::string("\x00\x00", 2));
  EXPECT_TRUE(header_only.closed_by_server(std::chrono::seconds(10)));
  expect_still_serving();
}

TEST_F(BadInput, AnotherProtocolVersionIsAnErrorNamingBoth) {
  RawClient raw(server_->port());
  raw.hello(server_->admin_token(), 99);
  const auto reply = raw.read();
  ASSERT_EQ(code_of(reply), proto::PROTOCOL);
  EXPECT_NE(reply->error().message().find("version 1"), std::string::npos)
      << reply->error().message();
  EXPECT_NE(reply->error().message().find("version 99"), std::string::npos)
      << reply->error().message();
  EXPECT_TRUE(raw.closed_by_server());
}

TEST_F(BadInput, RequestsBeforeHelloAreUnauthenticatedAndClosed) {
  RawClient raw(server_->port());
  proto::Request r;
  r.mutable_list_brains();
  raw.send_request(5, r);
  const auto reply = raw.read();
  EXPECT_EQ(code_of(reply), proto::UNAUTHENTICATED);
  EXPECT_EQ(reply->request_id(), 5u);
  EXPECT_TRUE(raw.closed_by_server());

  RawClient wrong(server_->port());
  wrong.hello(std::string(64, 'f'));
  EXPECT_EQ(code_of(wrong.read()), proto::UNAUTHENTICATED);
  EXPECT_TRUE(wrong.closed_by_server());
  expect_still_serving();
}

TEST_F(BadInput, ValidFramesWithNonsenseFieldsGetErrorsAndTheConnectionGoesOn) {
  create_brain("rex");
  RawClient raw(server_->port());
  raw.hello(server_->admin_token());
  ASSERT_TRUE(raw.read()->response().has_hello());
  std::uint64_t id = 10;
  const auto expect_error = [&](const proto::Request& r, proto::ErrorCode code) {
    raw.send_request(++id, r);
    const auto reply = raw.read();
    ASSERT_TRUE(reply) << "no answer to request " << id;
    EXPECT_EQ(reply->request_id(), id);
    EXPECT_EQ(code_of(reply), code) << reply->DebugString();
  };
  proto::Request r;
  r.mutable_show_brain()->set_name("../../etc/passwd");
  expect_error(r, proto::INVALID_ARGUMENT);
  r.mutable_show_brain()->set_name(std::string(100000, 'x'));
  expect_error(r, proto::INVALID_ARGUMENT);
  r.mutable_pull()->set_brain("rex");
  r.mutable_pull()->set_spec("head~99999999999999999999");
  expect_error(r, proto::INVALID_ARGUMENT);
  r.mutable_append_frames()->set_session_id(424242);
  expect_error(r, proto::PERMISSION_DENIED);
  r.mutable_show_session()->set_session_id(-1);
  expect_error(r, proto::NOT_FOUND);
  r.mutable_submit_job()->set_brain("rex");
  r.mutable_submit_job()->set_steps(-5);
  expect_error(r, proto::INVALID_ARGUMENT);
  r.mutable_create_brain()->set_name("odd");
  r.mutable_create_brain()->set_body("hexapod");
  expect_error(r, proto::INVALID_ARGUMENT);
  r.mutable_add_principal()->set_name("x");
  r.mutable_add_principal()->set_kind("cat");
  expect_error(r, proto::INVALID_ARGUMENT);
  {  // a brain state with a NaN weight and a wrong shape
    proto::Request push;
    push.mutable_push()->set_brain("rex");
    raw.send_request(++id, [&] {
      proto::Request pull;
      pull.mutable_pull()->set_brain("rex");
      return pull;
    }());
    proto::BrainState state = raw.read()->response().pulled().state();
    for (auto& t : *state.mutable_tensors()) {
      if (t.floats_size() > 0) {
        t.set_floats(0, std::numeric_limits<float>::quiet_NaN());
        break;
      }
    }
    *push.mutable_push()->mutable_state() = state;
    expect_error(push, proto::INVALID_ARGUMENT);
    state.mutable_tensors(0)->clear_floats();
    *push.mutable_push()->mutable_state() = state;
    expect_error(push, proto::INVALID_ARGUMENT);
  }
  expect_error(proto::Request(), proto::PROTOCOL);  // no kind at all
  {                                                 // a frame that is an Envelope but not a request
    proto::Envelope e;
    e.set_request_id(++id);
    e.mutable_response()->mutable_pong();
    raw.send(e);
    EXPECT_EQ(code_of(raw.read()), proto::PROTOCOL);
    EXPECT_TRUE(raw.closed_by_server());
  }
  expect_still_serving();
}

TEST_F(BadInput, AnIdleConnectionIsClosedAndAPingingOneIsNot) {
  RawClient idle(server_->port());
  idle.hello(server_->admin_token());
  ASSERT_TRUE(idle.read());
  auto pinging = connect(server_->admin_token());  // pings every heartbeat_s (1 s)
  EXPECT_TRUE(idle.closed_by_server(std::chrono::seconds(6)));
  // Well past the 3 s idle timeout for the pinging one too, from its first second on.
  std::this_thread::sleep_for(std::chrono::seconds(2));
  EXPECT_TRUE(pinging->alive());
  proto::Request r;
  r.mutable_list_brains();
  EXPECT_NO_THROW(pinging->call(r));
}

TEST_F(BadInput, ARequestAboveTheCallersRoleIsDeniedAndTheConnectionGoesOn) {
  create_brain("rex");
  const std::string viewer = add_principal("ana", "user", "viewer");
  auto c = connect(viewer);
  proto::Request create;
  create.mutable_create_brain()->set_name("mine");
  create.mutable_create_brain()->set_body("freenove");
  EXPECT_EQ(error_of(*c, create), ErrorKind::kPermissionDenied);
  proto::Request add;
  add.mutable_add_principal()->set_name("evil");
  add.mutable_add_principal()->set_kind("user");
  add.mutable_add_principal()->set_role("admin");
  EXPECT_EQ(error_of(*c, add), ErrorKind::kPermissionDenied);
  proto::Request list;
  list.mutable_list_brains();
  EXPECT_EQ(c->call(list).brains().brains_size(), 1);
}

}  // namespace
}  // namespace flocke
