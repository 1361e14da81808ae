// A running flocke-server for a test, an admin connection to it, and the few set-up
// steps most server tests share: a brain, a robot granted brains, a user of a role, a
// robot streaming a session.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/lib/server_connection.h"
#include "client/lib/session_stream.h"
#include "server_process.h"

namespace flocke::testing {

class ServerTest : public ::testing::Test {
 protected:
  // Extra flags for flocke-server (TLS, a config file); override before SetUp runs.
  virtual std::vector<std::string> server_flags() { return {}; }

  void SetUp() override {
    dir_ = fresh_folder("server");
    std::filesystem::create_directories(dir_ / "data");
    server_.emplace(dir_ / "data", server_flags());
    admin_ = connect(server_->admin_token());
  }
  void TearDown() override {
    admin_.reset();
    server_.reset();
    std::filesystem::remove_all(dir_);
  }

  virtual client::ConnectOptions options(const std::string& token) {
    client::ConnectOptions o;
    o.server = server_->address();
    o.token = token;
    o.connect_timeout = std::chrono::milliseconds(2000);
    return o;
  }
  std::unique_ptr<client::ServerConnection> connect(const std::string& token) {
    return client::ServerConnection::open(options(token));
  }
  std::string create_brain(const std::string& name) {
    proto::Request r;
    r.mutable_create_brain()->set_name(name);
    r.mutable_create_brain()->set_body("freenove");
    return admin_->call(r).brain().head().id();
  }
  std::string add_principal(const std::string& name, const std::string& kind,
                            const std::string& role = "") {
    proto::Request r;
    r.mutable_add_principal()->set_name(name);
    r.mutable_add_principal()->set_kind(kind);
    r.mutable_add_principal()->set_role(role);
    return admin_->call(r).token().token();
  }
  std::string add_robot(const std::string& name, const std::vector<std::string>& brains) {
    const std::string token = add_principal(name, "robot");
    for (const auto& b : brains) {
      proto::Request g;
      g.mutable_grant()->set_name(name);
      g.mutable_grant()->set_brain(b);
      admin_->call(g);
    }
    return token;
  }
  // Brain "rex" and robot "dog-1" granted it, streaming a live session in batches of
  // `frames_per_batch` (spooled under the test's folder).
  std::unique_ptr<client::SessionStream> start_robot_stream(int frames_per_batch) {
    create_brain("rex");
    client::SessionOptions o;
    o.connect = options(add_robot("dog-1", {"rex"}));
    o.brain = "rex";
    o.spool_dir = dir_ / "spool";
    o.frames_per_batch = frames_per_batch;
    return client::SessionStream::start(o);
  }
  proto::Pulled pull(client::ServerConnection& c, const std::string& brain,
                     const std::string& spec = "") {
    proto::Request r;
    r.mutable_pull()->set_brain(brain);
    r.mutable_pull()->set_spec(spec);
    return c.call(r).pulled();
  }
  // The kind of the error `request` gets, or nullopt if it succeeds.
  std::optional<ErrorKind> error_of(client::ServerConnection& c, const proto::Request& request,
                                    std::string* message = nullptr) {
    try {
      c.call(request);
      return std::nullopt;
    } catch (const Error& e) {
      if (message) *message = e.what();
      return e.kind();
    }
  }

  std::filesystem::path dir_;
  std::optional<ServerProcess> server_;
  std::unique_ptr<client::ServerConnection> admin_;
};

}  // namespace flocke::testing
