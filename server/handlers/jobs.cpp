// The jobs noun: submit (admin), list, show, watch (people), cancel (admin).
#include "server/handlers/handlers.h"

#include "server/job_spec.h"
#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;
namespace {

std::int64_t job_session(storage::BrainRegistry& reg, std::int64_t job) {
  storage::SessionFilter filter;
  filter.robot = job_robot_name(job);
  filter.limit = 1;
  const auto sessions = reg.sessions().list(filter);
  return sessions.empty() ? 0 : sessions.front().id;
}

proto::Job job_detail(storage::BrainRegistry& reg, const storage::JobInfo& info) {
  proto::Job out = to_wire(info);
  out.set_session_id(job_session(reg, info.id));
  return out;
}

}  // namespace

proto::Response handle_jobs(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kSubmitJob: {
      const auto& r = request.submit_job();
      require_admin(call.caller, "submit jobs");
      const auto brain = reg.brain(r.brain());
      const JobSpec spec = job_spec_from_request(r, brain.body, call.context.config.max_job_steps);
      std::string base;
      if (!r.fresh()) {
        if (!r.base().empty())
          base = reg.resolve(r.brain(), r.base());
        else
          base = reg.ref(r.brain(), "head").value_or("");
      }
      const std::int64_t id = reg.jobs().submit(r.brain(), job_spec_json(spec), base);
      if (call.context.jobs) call.context.jobs->job_submitted();
      *response.mutable_job() = job_detail(reg, reg.jobs().info(id));
      return response;
    }
    case R::kListJobs: {
      require_person(call.caller, "list jobs");
      response.mutable_jobs();
      for (const auto& j : reg.jobs().list())
        *response.mutable_jobs()->add_jobs() = job_detail(reg, j);  // with its session, as ShowJob
      return response;
    }
    case R::kShowJob: {
      require_person(call.caller, "see jobs");
      *response.mutable_job() = job_detail(reg, reg.jobs().info(request.show_job().job_id()));
      return response;
    }
    case R::kWatchJob: {
      require_person(call.caller, "watch jobs");
      const std::int64_t id = request.watch_job().job_id();
      reg.jobs().info(id);  // kNotFound before anything is subscribed
      call.context.hub.watch_job(id, WatchHub::Watcher{call.origin.sink, call.origin.request_id});
      // Read after subscribing, so an end in between is either seen here or published.
      const auto info = reg.jobs().info(id);
      if (info.status != storage::JobStatus::kQueued &&
          info.status != storage::JobStatus::kRunning) {
        proto::Event ended;
        ended.mutable_watch_ended()->set_reason(std::string(storage::job_status_name(info.status)));
        call.context.hub.publish_job(id, ended, true);
      }
      *response.mutable_job() = job_detail(reg, info);
      return response;
    }
    case R::kCancelJob: {
      require_admin(call.caller, "cancel jobs");
      const std::int64_t id = request.cancel_job().job_id();
      reg.jobs().cancel(id);
      if (call.context.jobs) call.context.jobs->job_cancelled(id);
      *response.mutable_job() = job_detail(reg, reg.jobs().info(id));
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a job request");
}

}  // namespace flocke::server
