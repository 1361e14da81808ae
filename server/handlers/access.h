// Who may do what, written once: every handler, wire or HTTP, calls these before it
// touches the store. An admin may do everything; a robot reaches only the brains it is
// granted and only its own sessions; a viewer only reads.
#pragma once

#include <cstdint>
#include <string>

#include "proto/error.h"
#include "storage/accounts.h"
#include "storage/brain_registry.h"

namespace flocke::server {

struct Caller {
  std::string name;
  storage::Role role = storage::Role::kViewer;
};

// kPermissionDenied: "'NAME' (ROLE) may not WHAT".
Error denied(const Caller& caller, const std::string& what);

void require_admin(const Caller& caller, const std::string& what);
// Any role but robot (jobs, the fleet).
void require_person(const Caller& caller, const std::string& what);
// Reads of a brain: admins and viewers read all; a robot its granted brains.
void require_read(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain);
// Pushes and sessions: admins, and robots on their granted brains.
void require_write(storage::BrainRegistry& reg, const Caller& caller, const std::string& brain);
// A session: an admin or viewer sees any; a robot only its own.
storage::SessionInfo session_for(storage::BrainRegistry& reg, const Caller& caller,
                                 std::int64_t id);

// Who a caller's pushes are recorded as: a robot, or a user.
storage::Author author_of(const Caller& caller);

}  // namespace flocke::server
