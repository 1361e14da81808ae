// The versions noun: the log, diffs, tags, rollback and undo, pull and push, the ref log.
#include "server/handlers/handlers.h"

#include "core/brain_diff.h"
#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;

proto::Response handle_versions(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kBrainLog: {
      const auto& r = request.brain_log();
      require_read(reg, call.caller, r.brain());
      auto* list = response.mutable_versions();
      for (const auto& v : reg.versions(r.brain())) {
        if (r.limit() != 0 && list->versions_size() >= static_cast<int>(r.limit())) break;
        *list->add_versions() = to_wire(v);
      }
      return response;
    }
    case R::kDiff: {
      const auto& r = request.diff();
      require_read(reg, call.caller, r.brain());
      const std::string from = reg.resolve(r.brain(), r.from().empty() ? "head~1" : r.from());
      const std::string to = reg.resolve(r.brain(), or_head(r.to()));
      proto::Diff diff = to_wire(diff_brain_states(reg.checkout(from), reg.checkout(to)));
      diff.set_from(from);
      diff.set_to(to);
      *response.mutable_diff() = std::move(diff);
      return response;
    }
    case R::kTag: {
      const auto& r = request.tag();
      require_admin(call.caller, "tag versions");
      if (r.tag() == "head") throw invalid("'head' moves by push and rollback, not by tag");
      const std::string target = reg.resolve(r.brain(), or_head(r.target()));
      const std::string current = reg.ref(r.brain(), r.tag()).value_or("");
      reg.move_ref(r.brain(), r.tag(), current, target, call.caller.name, "tag");
      response.mutable_ref()->set_ref(r.tag());
      response.mutable_ref()->set_version(target);
      proto::FleetEvent moved = fleet_event(call, "ref_moved", r.brain());
      moved.set_ref(r.tag());
      moved.set_version(target);
      moved.set_why("tag");
      call.context.hub.publish_fleet(std::move(moved));
      return response;
    }
    case R::kRollback: {
      const auto& r = request.rollback();
      require_admin(call.caller, "roll back refs");
      if (r.target().empty()) throw invalid("a rollback needs a target version (id, ref or ref~N)");
      const std::string ref = or_head(r.ref());
      const std::string now = reg.rollback(r.brain(), ref, r.target(), call.caller.name,
                                           r.why().empty() ? "rollback to " + r.target() : r.why());
      response.mutable_ref()->set_ref(ref);
      response.mutable_ref()->set_version(now);
      proto::FleetEvent moved = fleet_event(call, "ref_moved", r.brain());
      moved.set_ref(ref);
      moved.set_version(now);
      moved.set_why("rollback to " + r.target());
      call.context.hub.publish_fleet(std::move(moved));
      return response;
    }
    case R::kUndo: {
      const auto& r = request.undo();
      require_admin(call.caller, "undo ref moves");
      const std::string ref = or_head(r.ref());
      response.mutable_ref()->set_ref(ref);
      response.mutable_ref()->set_version(reg.undo(r.brain(), ref, call.caller.name));
      proto::FleetEvent moved = fleet_event(call, "ref_moved", r.brain());
      moved.set_ref(ref);
      moved.set_version(response.ref().version());
      moved.set_why("undo");
      call.context.hub.publish_fleet(std::move(moved));
      return response;
    }
    case R::kPull: {
      const auto& r = request.pull();
      require_read(reg, call.caller, r.brain());
      const std::string id = reg.resolve(r.brain(), or_head(r.spec()));
      auto* out = response.mutable_pulled();
      *out->mutable_version() = to_wire(reg.version(id));
      *out->mutable_state() = reg.checkout(id);
      call.context.metrics.pulls.fetch_add(1, std::memory_order_relaxed);
      return response;
    }
    case R::kPush: {
      const auto& r = request.push();
      require_write(reg, call.caller, r.brain());
      storage::PushOptions push;
      push.parent = r.parent();
      push.author = author_of(call.caller);
      push.message = r.message();
      if (r.session_id() != 0) {
        session_for(reg, call.caller, r.session_id());
        push.session = r.session_id();
      }
      push.branch_on_conflict = r.branch_on_conflict();
      push.branch = r.branch();
      *response.mutable_pushed() = to_wire(reg.push(r.brain(), r.state(), push));
      call.context.metrics.pushes.fetch_add(1, std::memory_order_relaxed);
      proto::FleetEvent pushed = fleet_event(call, "push", r.brain());
      pushed.set_session_id(r.session_id());
      pushed.set_version(response.pushed().version().id());
      pushed.set_ref(response.pushed().ref());
      call.context.hub.publish_fleet(std::move(pushed));
      return response;
    }
    case R::kRefLog: {
      const auto& r = request.ref_log();
      require_read(reg, call.caller, r.brain());
      response.mutable_ref_log();
      for (const auto& m : reg.ref_log(r.brain(), or_head(r.ref())))
        *response.mutable_ref_log()->add_moves() = to_wire(m);
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a version request");
}

}  // namespace flocke::server
