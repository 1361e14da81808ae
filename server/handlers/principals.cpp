// The robots-and-users noun: add, list, grant, revoke, rotate a token, remove.
#include "server/handlers/handlers.h"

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
      return response;
    }
    case R::kRemovePrincipal: {
      require_admin(call.caller, "remove robots or users");
      if (request.remove_principal().name() == call.caller.name)
        throw invalid("an admin cannot remove itself (another admin can)");
      reg.accounts().remove(request.remove_principal().name());
      response.mutable_done();
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a robots-or-users request");
}

}  // namespace flocke::server
