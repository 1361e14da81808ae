// The request handlers, one per noun. Each takes the requests of its noun, checks the
// caller's role (access.h) and answers from the store; the wire connection and the HTTP
// API both reach them through RequestDispatcher, so they share every handler and check.
#pragma once

#include "proto/api.pb.h"
#include "server/event_sink.h"
#include "server/handlers/access.h"
#include "server/server_context.h"

namespace flocke::server {

// What a request may use of the connection it came on: where its events go.
struct RequestOrigin {
  std::uint64_t request_id = 0;
  std::weak_ptr<EventSink> sink;
};

// One request's world: the server, a registry leased for it, who asks, and from where.
struct HandlerCall {
  ServerContext& context;
  storage::BrainRegistry& reg;
  const Caller& caller;
  const RequestOrigin& origin;
};

proto::Response handle_server(const HandlerCall& call, const proto::Request& request);
proto::Response handle_brains(const HandlerCall& call, const proto::Request& request);
proto::Response handle_versions(const HandlerCall& call, const proto::Request& request);
proto::Response handle_sessions(const HandlerCall& call, const proto::Request& request);
proto::Response handle_jobs(const HandlerCall& call, const proto::Request& request);
proto::Response handle_principals(const HandlerCall& call, const proto::Request& request);

// A fleet event of `kind` by the caller about `brain`, for the dashboards.
inline proto::FleetEvent fleet_event(const HandlerCall& call, const std::string& kind,
                                     const std::string& brain) {
  proto::FleetEvent event;
  event.set_kind(kind);
  event.set_robot(call.caller.name);
  event.set_brain(brain);
  return event;
}

// "" -> "head": the ref most requests default to.
inline std::string or_head(const std::string& ref) { return ref.empty() ? "head" : ref; }

inline Error invalid(const std::string& message) {
  return Error(ErrorKind::kInvalidArgument, message);
}

}  // namespace flocke::server
