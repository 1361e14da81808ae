// Storage and core records as wire messages (api.proto), one function each.
#pragma once

#include "core/brain_diff.h"
#include "proto/api.pb.h"
#include "storage/brain_registry.h"

namespace flocke::server {

proto::Version to_wire(const storage::VersionInfo& v);
proto::Pushed to_wire(const storage::PushResult& p);
proto::Session to_wire(const storage::SessionInfo& s);
proto::Job to_wire(const storage::JobInfo& j);
proto::Principal to_wire(const storage::Principal& p, const std::vector<std::string>& grants);
proto::RefMove to_wire(const storage::RefMove& m);
proto::Diff to_wire(const BrainDiff& d);

}  // namespace flocke::server
