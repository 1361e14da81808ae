// The typed API: each verb builds its request, calls, and takes the answer of its kind.
#include "client/lib/registry.h"

#include <string>

namespace flocke::client {
namespace {

// The name of a Request's or Response's kind ("pull", "pulled"), for messages.
std::string kind_name(const google::protobuf::Message& message, int kind) {
  const auto* field = message.GetDescriptor()->FindFieldByNumber(kind);
  return field ? field->name() : "nothing";
}

// The answer's `Reply`, or Error(kProtocol) naming what came instead of it to `request`.
template <class Reply>
Reply answer_of(const proto::Request& request, const proto::Response& response,
                bool (proto::Response::*has)() const,
                const Reply& (proto::Response::*get)() const) {
  if (!(response.*has)()) {
    throw Error(ErrorKind::kProtocol, "the server answered " +
                                          kind_name(response, response.kind_case()) + " to " +
                                          kind_name(request, request.kind_case()));
  }
  return (response.*get)();
}

// Sends `request` and waits for its answer of kind `Reply`.
template <class Reply>
Reply ask(ServerConnection& connection, const proto::Request& request,
          bool (proto::Response::*has)() const, const Reply& (proto::Response::*get)() const) {
  return answer_of(request, connection.call(request), has, get);
}

void ask_done(ServerConnection& connection, const proto::Request& request) {
  ask(connection, request, &proto::Response::has_done, &proto::Response::done);
}

}  // namespace

Registry Registry::connect(const ConnectOptions& options) {
  return Registry(std::shared_ptr<ServerConnection>(ServerConnection::open(options)));
}

Registry::Registry(std::shared_ptr<ServerConnection> connection)
    : connection_(std::move(connection)) {
  if (!connection_) throw Error(ErrorKind::kInvalidArgument, "a Registry needs a connection");
}

void Registry::ping() {
  proto::Request r;
  r.mutable_ping();
  ask(*connection_, r, &proto::Response::has_pong, &proto::Response::pong);
}

proto::ServerStatus Registry::server_status() {
  proto::Request r;
  r.mutable_server_status();
  return ask(*connection_, r, &proto::Response::has_server_status, &proto::Response::server_status);
}

proto::Brain Registry::create_brain(const NewBrain& brain) {
  proto::Request r;
  auto* c = r.mutable_create_brain();
  c->set_name(brain.name);
  c->set_body(brain.body);
  c->set_preset(brain.preset);
  c->set_seed(brain.seed);
  c->set_cpg(brain.cpg);
  return ask(*connection_, r, &proto::Response::has_brain, &proto::Response::brain);
}

proto::BrainList Registry::brains() {
  proto::Request r;
  r.mutable_list_brains();
  return ask(*connection_, r, &proto::Response::has_brains, &proto::Response::brains);
}

proto::Brain Registry::brain(const std::string& name) {
  proto::Request r;
  r.mutable_show_brain()->set_name(name);
  return ask(*connection_, r, &proto::Response::has_brain, &proto::Response::brain);
}

void Registry::delete_brain(const std::string& name) {
  proto::Request r;
  r.mutable_delete_brain()->set_name(name);
  ask_done(*connection_, r);
}

proto::VersionList Registry::log(const std::string& brain, std::uint32_t limit) {
  proto::Request r;
  r.mutable_brain_log()->set_brain(brain);
  r.mutable_brain_log()->set_limit(limit);
  return ask(*connection_, r, &proto::Response::has_versions, &proto::Response::versions);
}

proto::Diff Registry::diff(const std::string& brain, const std::string& from,
                           const std::string& to) {
  proto::Request r;
  auto* d = r.mutable_diff();
  d->set_brain(brain);
  d->set_from(from);
  d->set_to(to);
  return ask(*connection_, r, &proto::Response::has_diff, &proto::Response::diff);
}

proto::RefPosition Registry::tag(const std::string& brain, const std::string& tag,
                                 const std::string& target) {
  proto::Request r;
  auto* t = r.mutable_tag();
  t->set_brain(brain);
  t->set_tag(tag);
  t->set_target(target);
  return ask(*connection_, r, &proto::Response::has_ref, &proto::Response::ref);
}

proto::RefPosition Registry::rollback(const std::string& brain, const std::string& target,
                                      const std::string& ref, const std::string& why) {
  proto::Request r;
  auto* b = r.mutable_rollback();
  b->set_brain(brain);
  b->set_target(target);
  b->set_ref(ref);
  b->set_why(why);
  return ask(*connection_, r, &proto::Response::has_ref, &proto::Response::ref);
}

proto::RefPosition Registry::undo(const std::string& brain, const std::string& ref) {
  proto::Request r;
  r.mutable_undo()->set_brain(brain);
  r.mutable_undo()->set_ref(ref);
  return ask(*connection_, r, &proto::Response::has_ref, &proto::Response::ref);
}

proto::RefLog Registry::ref_log(const std::string& brain, const std::string& ref) {
  proto::Request r;
  r.mutable_ref_log()->set_brain(brain);
  r.mutable_ref_log()->set_ref(ref);
  return ask(*connection_, r, &proto::Response::has_ref_log, &proto::Response::ref_log);
}

proto::Pulled Registry::pull(const std::string& brain, const std::string& spec) {
  proto::Request r;
  r.mutable_pull()->set_brain(brain);
  r.mutable_pull()->set_spec(spec);
  return ask(*connection_, r, &proto::Response::has_pulled, &proto::Response::pulled);
}

proto::Pushed Registry::push(const Push& push) {
  proto::Request r;
  auto* p = r.mutable_push();
  p->set_brain(push.brain);
  *p->mutable_state() = *push.state;
  p->set_parent(push.parent);
  p->set_message(push.message);
  p->set_session_id(push.session_id);
  p->set_branch_on_conflict(push.branch_on_conflict);
  p->set_branch(push.branch);
  return ask(*connection_, r, &proto::Response::has_pushed, &proto::Response::pushed);
}

proto::Pushed Registry::import_brain(const std::string& name, const proto::BrainState& state,
                                     const std::string& body, const std::string& message) {
  proto::Request r;
  auto* i = r.mutable_import_brain();
  i->set_name(name);
  i->set_body(body);
  *i->mutable_state() = state;
  i->set_message(message);
  return ask(*connection_, r, &proto::Response::has_pushed, &proto::Response::pushed);
}

proto::SessionStarted Registry::start_session(const NewSession& session) {
  proto::Request r;
  auto* s = r.mutable_start_session();
  s->set_brain(session.brain);
  s->set_kind(session.kind);
  s->set_spec(session.spec);
  s->set_with_state(session.with_state);
  s->set_fresh(session.fresh);
  return ask(*connection_, r, &proto::Response::has_session_started,
             &proto::Response::session_started);
}

namespace {
proto::Request append_request(std::int64_t session_id, const proto::FrameBatch& batch) {
  proto::Request r;
  r.mutable_append_frames()->set_session_id(session_id);
  *r.mutable_append_frames()->mutable_batch() = batch;
  return r;
}
}  // namespace

proto::FramesAck Registry::append_frames(std::int64_t session_id, const proto::FrameBatch& batch) {
  return ask(*connection_, append_request(session_id, batch), &proto::Response::has_frames_ack,
             &proto::Response::frames_ack);
}

std::future<proto::Response> Registry::send_frames(std::int64_t session_id,
                                                   const proto::FrameBatch& batch) {
  return connection_->send(append_request(session_id, batch));
}

proto::Session Registry::end_session(const EndSession& end) {
  proto::Request r;
  auto* e = r.mutable_end_session();
  e->set_session_id(end.session_id);
  e->set_aborted(end.aborted);
  e->set_end_version(end.end_version);
  e->set_summary_json(end.summary_json);
  return ask(*connection_, r, &proto::Response::has_session, &proto::Response::session);
}

proto::Session Registry::resume_session(std::int64_t session_id) {
  proto::Request r;
  r.mutable_resume_session()->set_session_id(session_id);
  return ask(*connection_, r, &proto::Response::has_session, &proto::Response::session);
}

proto::SessionList Registry::sessions(const SessionQuery& query) {
  proto::Request r;
  auto* l = r.mutable_list_sessions();
  l->set_brain(query.brain);
  l->set_robot(query.robot);
  l->set_live_only(query.live_only);
  l->set_limit(query.limit);
  return ask(*connection_, r, &proto::Response::has_sessions, &proto::Response::sessions);
}

proto::Session Registry::session(std::int64_t session_id) {
  proto::Request r;
  r.mutable_show_session()->set_session_id(session_id);
  return ask(*connection_, r, &proto::Response::has_session, &proto::Response::session);
}

proto::Session Registry::stop_session(std::int64_t session_id, const std::string& reason) {
  proto::Request r;
  r.mutable_stop_session()->set_session_id(session_id);
  r.mutable_stop_session()->set_reason(reason);
  return ask(*connection_, r, &proto::Response::has_session, &proto::Response::session);
}

std::string Registry::export_csv(std::int64_t session_id) {
  proto::Request r;
  r.mutable_export_session()->set_session_id(session_id);
  return ask(*connection_, r, &proto::Response::has_csv, &proto::Response::csv).csv();
}

proto::FrameBatch Registry::read_frames(std::int64_t session_id, std::uint64_t from_sequence,
                                        std::uint32_t limit) {
  proto::Request r;
  auto* f = r.mutable_read_frames();
  f->set_session_id(session_id);
  f->set_from_sequence(from_sequence);
  f->set_limit(limit);
  return ask(*connection_, r, &proto::Response::has_frames, &proto::Response::frames);
}

void Registry::every_frame(std::int64_t session_id,
                           const std::function<void(const proto::Frame&)>& each,
                           std::uint32_t page_frames) {
  std::uint64_t from = 0;
  for (;;) {
    const proto::FrameBatch page = read_frames(session_id, from, page_frames);
    if (page.frames_size() == 0) return;
    for (const proto::Frame& frame : page.frames()) each(frame);
    from = page.frames(page.frames_size() - 1).sequence() + 1;
  }
}

proto::Series Registry::series(std::int64_t session_id, std::uint32_t buckets,
                               const std::vector<std::string>& columns) {
  proto::Request r;
  auto* s = r.mutable_read_series();
  s->set_session_id(session_id);
  s->set_buckets(buckets);
  for (const auto& c : columns) s->add_columns(c);
  return ask(*connection_, r, &proto::Response::has_series, &proto::Response::series);
}

proto::ReplayVerdict Registry::replay(std::int64_t session_id) {
  proto::Request r;
  r.mutable_replay_session()->set_session_id(session_id);
  return ask(*connection_, r, &proto::Response::has_replay, &proto::Response::replay);
}

proto::Session Registry::watch_session(std::int64_t session_id, EventHandler on_event) {
  proto::Request r;
  r.mutable_watch_session()->set_session_id(session_id);
  return answer_of(r, connection_->send_watch(r, std::move(on_event)).get(),
                   &proto::Response::has_session, &proto::Response::session);
}

proto::Job Registry::submit_job(const JobSpec& job) {
  proto::Request r;
  auto* s = r.mutable_submit_job();
  s->set_brain(job.brain);
  s->set_scene(job.scene);
  s->set_steps(job.steps);
  s->set_seed(job.seed);
  s->set_base(job.base);
  s->set_fresh(job.fresh);
  for (const auto& w : job.without) s->add_without(w);
  s->set_course(job.course);
  return ask(*connection_, r, &proto::Response::has_job, &proto::Response::job);
}

proto::JobList Registry::jobs() {
  proto::Request r;
  r.mutable_list_jobs();
  return ask(*connection_, r, &proto::Response::has_jobs, &proto::Response::jobs);
}

proto::Job Registry::job(std::int64_t job_id) {
  proto::Request r;
  r.mutable_show_job()->set_job_id(job_id);
  return ask(*connection_, r, &proto::Response::has_job, &proto::Response::job);
}

proto::Job Registry::cancel_job(std::int64_t job_id) {
  proto::Request r;
  r.mutable_cancel_job()->set_job_id(job_id);
  return ask(*connection_, r, &proto::Response::has_job, &proto::Response::job);
}

proto::Job Registry::watch_job(std::int64_t job_id, EventHandler on_event) {
  proto::Request r;
  r.mutable_watch_job()->set_job_id(job_id);
  return answer_of(r, connection_->send_watch(r, std::move(on_event)).get(),
                   &proto::Response::has_job, &proto::Response::job);
}

std::string Registry::add_principal(const std::string& name, const std::string& kind,
                                    const std::string& role) {
  proto::Request r;
  auto* a = r.mutable_add_principal();
  a->set_name(name);
  a->set_kind(kind);
  a->set_role(role);
  return ask(*connection_, r, &proto::Response::has_token, &proto::Response::token).token();
}

proto::PrincipalList Registry::principals() {
  proto::Request r;
  r.mutable_list_principals();
  return ask(*connection_, r, &proto::Response::has_principals, &proto::Response::principals);
}

proto::RobotList Registry::robots() {
  proto::Request r;
  r.mutable_list_robots();
  return ask(*connection_, r, &proto::Response::has_robots, &proto::Response::robots);
}

void Registry::grant(const std::string& name, const std::string& brain) {
  proto::Request r;
  r.mutable_grant()->set_name(name);
  r.mutable_grant()->set_brain(brain);
  ask_done(*connection_, r);
}

void Registry::revoke(const std::string& name, const std::string& brain) {
  proto::Request r;
  r.mutable_revoke()->set_name(name);
  r.mutable_revoke()->set_brain(brain);
  ask_done(*connection_, r);
}

std::string Registry::rotate_token(const std::string& name) {
  proto::Request r;
  r.mutable_rotate_token()->set_name(name);
  return ask(*connection_, r, &proto::Response::has_token, &proto::Response::token).token();
}

void Registry::remove_principal(const std::string& name) {
  proto::Request r;
  r.mutable_remove_principal()->set_name(name);
  ask_done(*connection_, r);
}

}  // namespace flocke::client
