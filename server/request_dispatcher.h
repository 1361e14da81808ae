// The front of the request handlers: one Request from an authenticated caller in, one
// Response out, or a flocke::Error the caller's transport (the wire connection, the HTTP
// API) turns into its error reply. Runs on a storage thread with a registry leased from
// the pool; knows nothing of sockets, so the fuzz target and the tests drive it directly.
// The handlers themselves, one per noun with its access rules, are in handlers/.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "proto/api.pb.h"
#include "server/handlers/access.h"
#include "server/handlers/handlers.h"
#include "server/server_context.h"

namespace flocke::server {

class RequestDispatcher {
 public:
  explicit RequestDispatcher(ServerContext& context) : context_(context) {}

  // Hello: the caller its token names; Error(kUnauthenticated) for a token nobody
  // holds, Error(kProtocol) naming both versions for another protocol version.
  Caller authenticate(const proto::Hello& hello);
  // The caller a token names, for the HTTP API's login and bearer tokens.
  Caller authenticate_token(const std::string& token);

  // Every request but Hello, Ping and AppendFrames (the connection handles those).
  proto::Response handle(const Caller& caller, const proto::Request& request,
                         const RequestOrigin& origin);

 private:
  ServerContext& context_;
};

}  // namespace flocke::server
