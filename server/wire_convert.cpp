// Field-by-field copies into wire messages.
#include "server/wire_convert.h"

#include <string>

namespace flocke::server {
namespace {

void fill(const WeightChange& c, const std::string& name, proto::WeightChange& out) {
  out.set_name(name);
  out.set_weights(c.weights);
  out.set_changed(c.changed);
  out.set_mean_abs_delta(c.mean_abs_delta);
  out.set_max_abs_delta(c.max_abs_delta);
}

void add_scalar(const char* name, const ScalarChange& c, proto::Diff& out) {
  auto* s = out.add_scalars();
  s->set_name(name);
  s->set_from(c.from);
  s->set_to(c.to);
}

}  // namespace

proto::Version to_wire(const storage::VersionInfo& v) {
  proto::Version out;
  out.set_id(v.id);
  out.set_brain(v.brain);
  for (const auto& p : v.parents) out.add_parents(p);
  out.set_author_kind(std::string(storage::author_kind_name(v.author.kind)));
  out.set_author(v.author.name);
  out.set_session_id(v.session.value_or(0));
  out.set_message(v.message);
  out.set_total_steps(v.total_steps);
  out.set_session_count(v.session_count);
  out.set_created_unix_ms(v.created_unix_ms);
  out.set_content_hash(v.content_hash);
  return out;
}

proto::Pushed to_wire(const storage::PushResult& p) {
  proto::Pushed out;
  *out.mutable_version() = to_wire(p.version);
  out.set_ref(p.ref);
  out.set_new_version(p.new_version);
  return out;
}

proto::Session to_wire(const storage::SessionInfo& s) {
  proto::Session out;
  out.set_id(s.id);
  out.set_brain(s.brain);
  out.set_robot(s.robot);
  out.set_kind(std::string(storage::session_kind_name(s.kind)));
  out.set_status(std::string(storage::session_status_name(s.status)));
  out.set_start_version(s.start_version);
  out.set_end_version(s.end_version);
  out.set_started_unix_ms(s.started_unix_ms);
  out.set_ended_unix_ms(s.ended_unix_ms);
  out.set_summary_json(s.summary_json);
  out.set_frame_count(s.frame_count);
  out.set_stored_bytes(s.stored_bytes);
  return out;
}

proto::Job to_wire(const storage::JobInfo& j) {
  proto::Job out;
  out.set_id(j.id);
  out.set_brain(j.brain);
  out.set_status(std::string(storage::job_status_name(j.status)));
  out.set_progress(j.progress);
  out.set_spec_json(j.spec_json);
  out.set_base_version(j.base_version);
  out.set_result_version(j.result_version);
  out.set_error(j.error);
  out.set_attempts(j.attempts);
  out.set_created_unix_ms(j.created_unix_ms);
  return out;
}

proto::Principal to_wire(const storage::Principal& p, const std::vector<std::string>& grants) {
  proto::Principal out;
  out.set_name(p.name);
  out.set_kind(p.kind == storage::PrincipalKind::kRobot ? "robot" : "user");
  out.set_role(std::string(storage::role_name(p.role)));
  out.set_created_unix_ms(p.created_unix_ms);
  for (const auto& g : grants) out.add_grants(g);
  return out;
}

proto::RefMove to_wire(const storage::RefMove& m) {
  proto::RefMove out;
  out.set_ref(m.ref);
  out.set_old_version(m.old_version);
  out.set_new_version(m.new_version);
  out.set_who(m.who);
  out.set_why(m.why);
  out.set_at_unix_ms(m.at_unix_ms);
  return out;
}

proto::Diff to_wire(const BrainDiff& d) {
  proto::Diff out;
  for (const auto& g : d.synapse_groups) {
    fill(g.change, std::string(population_name(g.from)) + "->" + std::string(population_name(g.to)),
         *out.add_synapse_groups());
  }
  for (const auto& p : d.populations) {
    fill(p.change, std::string(population_name(p.to)), *out.add_populations());
  }
  fill(d.parallel_fibres, "parallel fibres", *out.mutable_parallel_fibres());
  fill(d.readout_imitation, "readout (imitation)", *out.add_readouts());
  fill(d.readout_reward, "readout (reward)", *out.add_readouts());
  add_scalar("total_steps", d.total_steps, out);
  add_scalar("session_count", d.session_count, out);
  add_scalar("competence", d.competence, out);
  add_scalar("cpg_weight", d.cpg_weight, out);
  return out;
}

}  // namespace flocke::server
