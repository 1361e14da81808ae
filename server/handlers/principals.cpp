// The robots-and-users noun: add, list, grant, revoke, rotate a token, remove.
#include "server/handlers/handlers.h"

#include <map>

#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;

proto::Response handle_principals(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kAddPrincipal: {
      const auto& r = request.add_principal();
      require_admin(call.caller, "add robots or users");
      storage::PrincipalKind kind;
      if (r.kind() == "robot")
        kind = storage::PrincipalKind::kRobot;
      else if (r.kind() == "user")
        kind = storage::PrincipalKind::kUser;
      else
        throw invalid("a principal is a robot or a user, not '" + r.kind() + "'");
      const Role role =
          r.role().empty() ? (kind == storage::PrincipalKind::kRobot ? Role::kRobot : Role::kViewer)
                           : storage::role_from_name(r.role());
      response.mutable_token()->set_name(r.name());
      response.mutable_token()->set_token(reg.accounts().add(r.name(), kind, role));
      return response;
    }
    case R::kListPrincipals: {
      require_admin(call.caller, "list robots and users");
      response.mutable_principals();
      for (const auto& p : reg.accounts().list())
        *response.mutable_principals()->add_principals() =
            to_wire(p, reg.accounts().grants(p.name));
      return response;
    }
    case R::kListRobots: {
      require_person(call.caller, "list the fleet");
      response.mutable_robots();
      const auto presence = call.context.presence.snapshot();
      storage::SessionFilter live;
      live.live_only = true;
      live.limit = 1'000'000;
      live.with_counts = false;
      std::map<std::string, storage::SessionInfo> newest_live;  // the list is newest first
      for (auto& s : reg.sessions().list(live)) newest_live.try_emplace(s.robot, std::move(s));
      for (const auto& p : reg.accounts().list()) {
        if (p.kind != storage::PrincipalKind::kRobot) continue;
        proto::Robot& robot = *response.mutable_robots()->add_robots();
        robot.set_name(p.name);
        for (const auto& brain : reg.accounts().grants(p.name)) robot.add_grants(brain);
        if (const auto it = presence.find(p.name); it != presence.end()) {
          robot.set_online(it->second.connections > 0);
          robot.set_last_seen_unix_ms(it->second.last_seen_unix_ms);
        }
        const auto session = newest_live.find(p.name);
        if (session == newest_live.end()) continue;
        robot.set_session_id(session->second.id);
        robot.set_brain(session->second.brain);
        robot.set_version(session->second.start_version);
        if (const auto frame = call.context.hub.last_frame(session->second.id)) {
          robot.set_competence(frame->competence());
          robot.set_cpg_weight(frame->cpg_weight());
          robot.set_actor_share(frame->actor_share());
        }
      }
      return response;
    }
    case R::kGrant: {
      require_admin(call.caller, "grant brains");
      reg.accounts().grant(request.grant().name(), request.grant().brain());
      response.mutable_done();
      return response;
    }
    case R::kRevoke: {
      require_admin(call.caller, "revoke grants");
      reg.accounts().revoke(request.revoke().name(), request.revoke().brain());
      response.mutable_done();
      return response;
    }
    case R::kRotateToken: {
      const std::string& name = request.rotate_token().name();
      if (name != call.caller.name) require_admin(call.caller, "rotate another's token");
      response.mutable_token()->set_name(name);
      response.mutable_token()->set_token(reg.accounts().rotate_token(name));
      call.context.web_sessions.close_all_of(name);  // a rotated token logs its holder out
      return response;
    }
    case R::kRemovePrincipal: {
      require_admin(call.caller, "remove robots or users");
      if (request.remove_principal().name() == call.caller.name)
        throw invalid("an admin cannot remove itself (another admin can)");
      reg.accounts().remove(request.remove_principal().name());
      call.context.web_sessions.close_all_of(request.remove_principal().name());
      response.mutable_done();
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a robots-or-users request");
}

}  // namespace flocke::server
