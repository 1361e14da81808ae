// The brains noun: create (a fresh first version), list, show, delete, import.
#include "server/handlers/handlers.h"

#include "core/brain.h"
#include "core/brain_state.h"
#include "models/brain_defaults.h"
#include "server/wire_convert.h"

namespace flocke::server {

using storage::Role;
namespace {

proto::Brain brain_detail(storage::BrainRegistry& reg, const storage::BrainInfo& info) {
  proto::Brain out;
  out.set_name(info.name);
  out.set_body(info.body);
  out.set_preset(info.topology_preset);
  out.set_fingerprint(info.topology_fingerprint);
  out.set_created_unix_ms(info.created_unix_ms);
  for (const auto& [ref, version] : reg.refs(info.name)) (*out.mutable_refs())[ref] = version;
  if (const auto head = reg.ref(info.name, "head"))
    *out.mutable_head() = to_wire(reg.version(*head));
  return out;
}

// A fresh brain of `body`, saved: what `brain create` stores as the first version.
proto::BrainState fresh_brain_state(const proto::CreateBrain& request) {
  const BodyDescription body = body_description_by_name(request.body());
  BrainChoice choice;
  choice.preset = request.preset();
  choice.seed = request.seed() == 0 ? 1 : request.seed();
  choice.cpg = cpg_kind_from_name(request.cpg().empty() ? "sine" : request.cpg());
  const Brain brain(default_brain_config(body, choice));
  return save_brain_state(brain);
}

}  // namespace

proto::Response handle_brains(const HandlerCall& call, const proto::Request& request) {
  using R = proto::Request;
  storage::BrainRegistry& reg = call.reg;
  proto::Response response;
  switch (request.kind_case()) {
    case R::kCreateBrain: {
      const auto& r = request.create_brain();
      require_admin(call.caller, "create brains");
      if (!storage::is_valid_name(r.name())) {
        throw invalid("'" + r.name() +
                      "' is not a brain name (1-64 of a-z 0-9 . _ -, starting with a letter or "
                      "digit)");
      }
      const proto::BrainState state = fresh_brain_state(r);
      reg.create_brain(r.name(), r.body(), state.topology_preset(), state.topology_fingerprint());
      storage::PushOptions push;
      push.author = author_of(call.caller);
      push.message = "created";
      try {
        reg.push(r.name(), state, push);
      } catch (const Error&) {
        // No brain without its first version (a full disk between the two): take it back.
        try {
          reg.delete_brain(r.name());
        } catch (const Error&) {
        }
        throw;
      }
      *response.mutable_brain() = brain_detail(reg, reg.brain(r.name()));
      return response;
    }
    case R::kListBrains: {
      auto* list = response.mutable_brains();
      for (const auto& b : reg.brains()) {
        if (call.caller.role == Role::kRobot &&
            !reg.accounts().is_granted(call.caller.name, b.name))
          continue;
        *list->add_brains() = brain_detail(reg, b);
      }
      return response;
    }
    case R::kShowBrain: {
      const std::string& name = request.show_brain().name();
      require_read(reg, call.caller, name);
      *response.mutable_brain() = brain_detail(reg, reg.brain(name));
      return response;
    }
    case R::kDeleteBrain: {
      require_admin(call.caller, "delete brains");
      reg.delete_brain(request.delete_brain().name());
      response.mutable_done();
      return response;
    }
    case R::kImportBrain: {
      const auto& r = request.import_brain();
      require_admin(call.caller, "import brains");
      check_brain_state(r.state());
      std::string parent;
      try {
        const auto info = reg.brain(r.name());
        if (info.topology_preset != r.state().topology_preset()) {
          throw invalid("brain '" + r.name() + "' is a " + info.topology_preset +
                        " brain; the file holds a " + r.state().topology_preset() + " one");
        }
        parent = reg.ref(r.name(), "head").value_or("");
      } catch (const Error& e) {
        if (e.kind() != ErrorKind::kNotFound) throw;
        reg.create_brain(r.name(), r.body().empty() ? "freenove" : r.body(),
                         r.state().topology_preset(), r.state().topology_fingerprint());
      }
      storage::PushOptions push;
      push.parent = parent;
      push.author = storage::Author{storage::AuthorKind::kImport, call.caller.name};
      push.message = r.message().empty() ? "import" : r.message();
      *response.mutable_pushed() = to_wire(reg.push(r.name(), r.state(), push));
      return response;
    }
    default: break;
  }
  throw Error(ErrorKind::kProtocol, "not a brain request");
}

}  // namespace flocke::server
