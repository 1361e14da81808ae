// The request handlers: one Request from an authenticated caller in, one Response out,
// or a flocke::Error the connection turns into an ErrorReply. Runs on a storage thread
// with a registry leased from the pool; knows nothing of sockets, so the fuzz target and
// the tests drive it directly. Roles: an admin may do everything; a robot reaches only
// the brains it is granted and only its own sessions; a viewer only reads.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "proto/api.pb.h"
#include "server/event_sink.h"
#include "server/server_context.h"
#include "storage/accounts.h"

namespace flocke::server {

struct Caller {
  std::string name;
  storage::Role role = storage::Role::kViewer;
};

// What a request may use of the connection it came on: where its events go.
struct RequestOrigin {
  std::uint64_t request_id = 0;
  std::weak_ptr<EventSink> sink;
};

class RequestDispatcher {
 public:
  explicit RequestDispatcher(ServerContext& context) : context_(context) {}

  // Hello: the caller its token names; Error(kUnauthenticated) for a token nobody
  // holds, Error(kProtocol) naming both versions for another protocol version.
  Caller authenticate(const proto::Hello& hello);

  // Every request but Hello, Ping and AppendFrames (the connection handles those).
  proto::Response handle(const Caller& caller, const proto::Request& request,
                         const RequestOrigin& origin);

 private:
  ServerContext& context_;
};

}  // namespace flocke::server
