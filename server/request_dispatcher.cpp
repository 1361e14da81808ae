// Routes each request kind to the handler of its noun.
#include "server/request_dispatcher.h"

namespace flocke::server {

Caller RequestDispatcher::authenticate(const proto::Hello& hello) {
  if (hello.protocol_version() != proto::PROTOCOL_VERSION) {
    throw Error(ErrorKind::kProtocol,
                "this server speaks protocol version " + std::to_string(proto::PROTOCOL_VERSION) +
                    ", the client sent version " + std::to_string(hello.protocol_version()) +
                    ": use a flocke client of the same release");
  }
  return authenticate_token(hello.token());
}

Caller RequestDispatcher::authenticate_token(const std::string& token) {
  auto reg = context_.pool.acquire();
  const auto who = reg->accounts().authenticate(token);
  if (!who) {
    throw Error(ErrorKind::kUnauthenticated,
                token.empty() ? "no token: pass --token or set FLOCKE_TOKEN"
                              : "the token is not valid (revoked, rotated or mistyped)");
  }
  return Caller{who->name, who->role};
}

proto::Response RequestDispatcher::handle(const Caller& caller, const proto::Request& request,
                                          const RequestOrigin& origin) {
  using R = proto::Request;
  auto reg_lease = context_.pool.acquire();
  const HandlerCall call{context_, *reg_lease, caller, origin};
  switch (request.kind_case()) {
    case R::kServerStatus: return handle_server(call, request);

    case R::kCreateBrain:
    case R::kListBrains:
    case R::kShowBrain:
    case R::kDeleteBrain:
    case R::kImportBrain: return handle_brains(call, request);

    case R::kBrainLog:
    case R::kDiff:
    case R::kTag:
    case R::kRollback:
    case R::kUndo:
    case R::kPull:
    case R::kPush:
    case R::kRefLog: return handle_versions(call, request);

    case R::kStartSession:
    case R::kEndSession:
    case R::kResumeSession:
    case R::kListSessions:
    case R::kShowSession:
    case R::kExportSession:
    case R::kReadFrames:
    case R::kReadSeries:
    case R::kReplaySession:
    case R::kStopSession:
    case R::kWatchSession: return handle_sessions(call, request);

    case R::kSubmitJob:
    case R::kListJobs:
    case R::kShowJob:
    case R::kWatchJob:
    case R::kCancelJob: return handle_jobs(call, request);

    case R::kAddPrincipal:
    case R::kListPrincipals:
    case R::kGrant:
    case R::kRevoke:
    case R::kRotateToken:
    case R::kRemovePrincipal:
    case R::kListRobots: return handle_principals(call, request);

    case R::kHello: throw Error(ErrorKind::kProtocol, "Hello comes once, first");
    case R::kPing:
    case R::kAppendFrames:
      throw Error(ErrorKind::kProtocol, "ping and frames are answered by the connection");
    case R::KIND_NOT_SET: break;
  }
  throw Error(ErrorKind::kProtocol,
              "a request of no kind this server knows (empty, or from a newer client)");
}

}  // namespace flocke::server
