// Tokens never appear in the log nor, in plain text, in the store; a robot reaches only
// its own brains and sessions; a viewer cannot write; a TLS server refuses a plain client.
#include <thread>

#include "client/lib/session_stream.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include <boost/asio/ssl.hpp>
#include <boost/beast/ssl.hpp>

#include "http_client.h"
#include "raw_client.h"
#include "server_fixture.h"

namespace flocke {
namespace {

class Security : public testing::ServerTest {};

TEST_F(Security, NoTokenIsLoggedOrStoredInPlainText) {
  create_brain("rex");
  std::vector<std::string> tokens = {server_->admin_token(), add_robot("dog-1", {"rex"}),
                                     add_principal("ana", "user", "viewer")};
  proto::Request rotate;
  rotate.mutable_rotate_token()->set_name("dog-1");
  tokens.push_back(admin_->call(rotate).token().token());
  const std::string wrong(64, 'e');
  tokens.push_back(wrong);
  for (const auto& t : tokens) {  // each token used once, good or bad
    try {
      connect(t);
    } catch (const Error&) {
    }
  }
  admin_.reset();
  EXPECT_EQ(server_->stop(), 0);  // checkpoint the WAL into the store file too
  const std::string log = server_->log();
  ASSERT_NE(log.find("connected"), std::string::npos) << "the log is not the server's: " << log;
  std::string store;
  for (const char* f : {"registry.db", "registry.db-wal"})
    store += testing::read_text(server_->data() / f);
  ASSERT_GT(store.size(), 10000u);
  for (const auto& t : tokens) {
    EXPECT_EQ(log.find(t), std::string::npos) << "a token in the log";
    EXPECT_EQ(store.find(t), std::string::npos) << "a token in plain text in the store";
  }
}

TEST_F(Security, ARobotReachesOnlyItsOwnBrainsAndSessions) {
  create_brain("rex");
  create_brain("max");
  const std::string dog1 = add_robot("dog-1", {"rex"});
  const std::string dog2 = add_robot("dog-2", {"max"});
  auto one = connect(dog1);
  auto two = connect(dog2);
  EXPECT_NO_THROW(pull(*one, "rex"));
  proto::Request pull_other;
  pull_other.mutable_pull()->set_brain("max");
  EXPECT_EQ(error_of(*one, pull_other), ErrorKind::kPermissionDenied);
  proto::Request log_other;
  log_other.mutable_brain_log()->set_brain("max");
  EXPECT_EQ(error_of(*one, log_other), ErrorKind::kPermissionDenied);
  proto::Request push_other;
  push_other.mutable_push()->set_brain("max");
  *push_other.mutable_push()->mutable_state() = pull(*two, "max").state();
  EXPECT_EQ(error_of(*one, push_other), ErrorKind::kPermissionDenied);
  proto::Request start_other;
  start_other.mutable_start_session()->set_brain("max");
  EXPECT_EQ(error_of(*one, start_other), ErrorKind::kPermissionDenied);
  // A brain that does not exist reads the same as one not granted: names cannot be probed.
  for (const char* name : {"no-such-brain", "max"}) {
    proto::Request show_brain;
    show_brain.mutable_show_brain()->set_name(name);
    EXPECT_EQ(error_of(*one, show_brain), ErrorKind::kPermissionDenied) << name;
    proto::Request pull_any;
    pull_any.mutable_pull()->set_brain(name);
    EXPECT_EQ(error_of(*one, pull_any), ErrorKind::kPermissionDenied) << name;
    proto::Request ref_log;
    ref_log.mutable_ref_log()->set_brain(name);
    EXPECT_EQ(error_of(*one, ref_log), ErrorKind::kPermissionDenied) << name;
  }

  proto::Request start;
  start.mutable_start_session()->set_brain("max");
  const std::int64_t theirs = two->call(start).session_started().session().id();
  proto::Request show;
  show.mutable_show_session()->set_session_id(theirs);
  EXPECT_EQ(error_of(*one, show), ErrorKind::kPermissionDenied);
  proto::Request csv;
  csv.mutable_export_session()->set_session_id(theirs);
  EXPECT_EQ(error_of(*one, csv), ErrorKind::kPermissionDenied);
  proto::Request watch;
  watch.mutable_watch_session()->set_session_id(theirs);
  EXPECT_EQ(error_of(*one, watch), ErrorKind::kPermissionDenied);
  proto::Request end;
  end.mutable_end_session()->set_session_id(theirs);
  EXPECT_EQ(error_of(*one, end), ErrorKind::kPermissionDenied);
  proto::Request list;
  list.mutable_list_sessions()->set_robot("dog-2");  // asks for another's: gets only its own
  EXPECT_EQ(one->call(list).sessions().sessions_size(), 0);
  proto::Request brains;
  brains.mutable_list_brains();
  const auto visible = one->call(brains).brains().brains();
  ASSERT_EQ(visible.size(), 1);
  EXPECT_EQ(visible[0].name(), "rex");
  proto::Request jobs;
  jobs.mutable_list_jobs();
  EXPECT_EQ(error_of(*one, jobs), ErrorKind::kPermissionDenied);
}

TEST_F(Security, AViewerReadsButCannotPushStartSessionsOrSendFrames) {
  create_brain("rex");
  const std::string robot = add_robot("dog-1", {"rex"});
  auto viewer = connect(add_principal("ana", "user", "viewer"));
  const proto::Pulled head = pull(*viewer, "rex");
  proto::Request push;
  push.mutable_push()->set_brain("rex");
  push.mutable_push()->set_parent(head.version().id());
  *push.mutable_push()->mutable_state() = head.state();
  push.mutable_push()->mutable_state()->mutable_counters()->set_total_steps(5);
  EXPECT_EQ(error_of(*viewer, push), ErrorKind::kPermissionDenied);
  proto::Request start;
  start.mutable_start_session()->set_brain("rex");
  EXPECT_EQ(error_of(*viewer, start), ErrorKind::kPermissionDenied);
  proto::Request rollback;
  rollback.mutable_rollback()->set_brain("rex");
  rollback.mutable_rollback()->set_target("head");
  EXPECT_EQ(error_of(*viewer, rollback), ErrorKind::kPermissionDenied);

  // A robot's live session: the viewer may look at it, never write into it.
  auto dog = connect(robot);
  const std::int64_t session = dog->call(start).session_started().session().id();
  proto::Request show;
  show.mutable_show_session()->set_session_id(session);
  EXPECT_EQ(viewer->call(show).session().status(), "live");
  proto::Request frames;
  frames.mutable_append_frames()->set_session_id(session);
  auto* f = frames.mutable_append_frames()->mutable_batch()->add_frames();
  f->set_time_s(1.0);
  EXPECT_EQ(error_of(*viewer, frames), ErrorKind::kPermissionDenied);
  EXPECT_EQ(viewer->call(show).session().frame_count(), 0);
  EXPECT_EQ(pull(*admin_, "rex").version().id(), head.version().id());
}

class TlsServer : public testing::ServerTest {
 protected:
  std::vector<std::string> server_flags() override {
    cert_ = dir_ / "cert.pem";
    const auto key = dir_ / "key.pem";
    const std::string command =
        "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=127.0.0.1 "
        "-addext subjectAltName=IP:127.0.0.1 -keyout " +
        key.string() + " -out " + cert_.string() + " 2>/dev/null";
    if (std::system(command.c_str()) != 0) ADD_FAILURE() << "openssl could not make a certificate";
    return {"--tls-cert", cert_.string(), "--tls-key", key.string()};
  }
  client::ConnectOptions options(const std::string& token) override {
    client::ConnectOptions o = ServerTest::options(token);
    o.tls = true;
    o.tls_ca = cert_;
    return o;
  }
  std::filesystem::path cert_;
};

TEST_F(TlsServer, ATlsClientIsServedAndAPlainOneIsRefused) {
  proto::Request list;
  list.mutable_list_brains();
  EXPECT_NO_THROW(admin_->call(list));  // the fixture's admin connected over TLS

  client::ConnectOptions plain = ServerTest::options(server_->admin_token());
  EXPECT_THROW(client::ServerConnection::open(plain), Error);
  testing::RawClient raw(server_->port());
  raw.hello(server_->admin_token());
  EXPECT_FALSE(raw.read(std::chrono::seconds(3)).has_value()) << "a plain Hello was answered";

  client::ConnectOptions untrusting = options(server_->admin_token());
  untrusting.tls_ca.clear();  // the system's CAs do not know our certificate
  EXPECT_THROW(client::ServerConnection::open(untrusting), Error);
  EXPECT_NO_THROW(admin_->call(list));
}

// The HTTP port speaks TLS when the wire does: the dashboard's cookie never crosses in clear.
TEST_F(TlsServer, TheHttpPortIsTlsToo) {
  namespace asio = boost::asio;
  namespace beast = boost::beast;
  asio::io_context io;
  asio::ssl::context tls(asio::ssl::context::tls_client);
  tls.load_verify_file(cert_.string());
  tls.set_verify_mode(asio::ssl::verify_peer);
  beast::ssl_stream<beast::tcp_stream> stream(io, tls);
  beast::get_lowest_layer(stream).expires_after(std::chrono::seconds(10));
  beast::get_lowest_layer(stream).connect(
      asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"),
                              static_cast<unsigned short>(server_->http_port())));
  stream.handshake(asio::ssl::stream_base::client);
  beast::http::request<beast::http::string_body> request(beast::http::verb::get, "/api/v1/me", 11);
  request.set(beast::http::field::host, "127.0.0.1");
  beast::http::write(stream, request);
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> response;
  beast::http::read(stream, buffer, response);
  EXPECT_EQ(response.result_int(), 200u);
  EXPECT_NE(response.body().find("logged_in"), std::string::npos);

  EXPECT_THROW(testing::http_request(server_->http_port(), "GET", "/api/v1/me"), std::exception)
      << "plain HTTP is not answered";
}

}  // namespace
}  // namespace flocke
