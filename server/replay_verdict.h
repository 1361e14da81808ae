// ReplaySession: a stored session replayed bit for bit on the server, as `flocke session
// replay` does on a client, so the dashboard can show whether a recording still explains
// its brain. Runs on a storage thread; its time grows with the session (one brain step a
// frame, about 13 us on the Freenove's network).
#pragma once

#include "proto/api.pb.h"
#include "storage/brain_registry.h"

namespace flocke::server {

// Error(kInvalidArgument) for a session still live, or one whose start cannot be rebuilt.
proto::ReplayVerdict replay_stored_session(storage::BrainRegistry& reg,
                                           const storage::SessionInfo& session);

}  // namespace flocke::server
