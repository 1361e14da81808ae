// The server noun: its status, for any role (the data dir for admins only).
#include "server/handlers/handlers.h"

#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;

proto::Response handle_server(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kServerStatus: {
      auto* s = response.mutable_server_status();
      s->set_server("flocke-server " FLOCKE_VERSION);
      s->set_uptime_s(call.context.uptime_s());
      s->set_connections(static_cast<std::uint32_t>(call.context.metrics.connections.load()));
      storage::SessionFilter live;
      live.live_only = true;
      live.limit = 1'000'000;
      live.with_counts = false;
      s->set_live_sessions(static_cast<std::uint32_t>(reg.sessions().list(live).size()));
      const JobCounts jobs = count_jobs(reg);
      s->set_queued_jobs(jobs.queued);
      s->set_running_jobs(jobs.running);
      s->set_brains(reg.brains().size());
      s->set_store_bytes(call.context.store_bytes());
      if (call.caller.role == Role::kAdmin) s->set_data_dir(call.context.config.data_dir.string());
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a server request");
}

}  // namespace flocke::server
