// The access rules.
#include "server/handlers/access.h"

namespace flocke::server {

using storage::Role;

Error denied(const Caller& caller, const std::string& what) {
  return Error(ErrorKind::kPermissionDenied, "'" + caller.name + "' (" +
                                                 std::string(storage::role_name(caller.role)) +
                                                 ") may not " + what);
}

void require_admin(const Caller& caller, const std::string& what) {
  if (caller.role != Role::kAdmin) throw denied(caller, what);
}

void require_person(const Caller& caller, const std::string& what) {
  if (caller.role == Role::kRobot) throw denied(caller, what);
}

void require_read(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain) {
  if (caller.role == Role::kRobot && !reg.accounts().is_granted(caller.name, brain)) {
    throw denied(caller, "reach brain '" + brain + "': it is not granted to it");
  }
}

void require_write(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain) {
  if (caller.role == Role::kViewer) throw denied(caller, "change brain '" + brain + "'");
  require_read(reg, caller, brain);
}

storage::SessionInfo session_for(storage::BrainRegistry& reg, const Caller& caller,
                                 std::int64_t id) {
  storage::SessionInfo s = reg.sessions().info(id);
  if (caller.role == Role::kRobot && s.robot != caller.name) {
    throw denied(caller, "reach session " + std::to_string(id) + " of robot '" + s.robot + "'");
  }
  return s;
}

storage::Author author_of(const Caller& caller) {
  return storage::Author{
      caller.role == Role::kRobot ? storage::AuthorKind::kRobot : storage::AuthorKind::kUser,
      caller.name};
}

}  // namespace flocke::server
