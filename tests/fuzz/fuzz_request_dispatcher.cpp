// libFuzzer target for the request handlers (server/request_dispatcher.h): every field of
// a request comes from a client, so no request from any role may crash the server or throw
// anything but a flocke::Error (which the connection turns into an ErrorReply). Input:
// byte 0 picks the caller (mod 3: admin, robot "dog-1", viewer), the rest is a Request.
// One store serves the whole run; it starts with brain "rex" (freenove) granted to dog-1,
// a live session of dog-1 (id 1) and a queued job (id 1), and the brain, the robot and its
// grant are put back whenever an input has removed them, so robot paths stay reachable.
// An answer must have the reply kind proto/README.md documents for its request.
#include <google/protobuf/stubs/logging.h>
#include <stdlib.h>  // mkdtemp

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <typeinfo>

#include "proto/api.pb.h"
#include "proto/error.h"
#include "server/request_dispatcher.h"
#include "server/server_context.h"
#include "storage/accounts.h"

namespace {

using flocke::server::Caller;
using flocke::storage::Role;

constexpr const char* kBrain = "rex";
const Caller kCallers[] = {
    {"admin", Role::kAdmin}, {"dog-1", Role::kRobot}, {"viewer-1", Role::kViewer}};
const Caller& kAdmin = kCallers[0];
const Caller& kRobot = kCallers[1];

// Leaked on purpose: a static destructor would stop the ingest thread and close the store
// while libFuzzer exits, which tests nothing.
flocke::server::ServerContext* context = nullptr;
flocke::server::RequestDispatcher* dispatcher = nullptr;
std::filesystem::path data_dir;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_request_dispatcher: %s\n", what.c_str());
  std::abort();
}

// A setup request that must succeed.
flocke::proto::Response must(const Caller& caller, const flocke::proto::Request& request) {
  try {
    return dispatcher->handle(caller, request, {});
  } catch (const std::exception& e) {
    fail("setup request failed: " + request.ShortDebugString() + ": " + e.what());
  }
}

flocke::proto::Request add_principal(const std::string& name, const std::string& kind,
                                     const std::string& role) {
  flocke::proto::Request r;
  r.mutable_add_principal()->set_name(name);
  r.mutable_add_principal()->set_kind(kind);
  r.mutable_add_principal()->set_role(role);
  return r;
}

// Puts back brain rex, robot dog-1 and its grant if an input removed them.
void restore_fixture() {
  bool has_robot, has_brain, granted;
  {
    auto reg = context->pool.acquire();
    has_robot = reg->accounts().find(kRobot.name).has_value();
    try {
      reg->brain(kBrain);
      has_brain = true;
    } catch (const flocke::Error&) {
      has_brain = false;
    }
    granted = has_robot && has_brain && reg->accounts().is_granted(kRobot.name, kBrain);
  }
  if (!has_robot) must(kAdmin, add_principal(kRobot.name, "robot", "robot"));
  if (!has_brain) {
    flocke::proto::Request r;
    r.mutable_create_brain()->set_name(kBrain);
    r.mutable_create_brain()->set_body("freenove");
    must(kAdmin, r);
  }
  if (!granted) {
    flocke::proto::Request r;
    r.mutable_grant()->set_name(kRobot.name);
    r.mutable_grant()->set_brain(kBrain);
    must(kAdmin, r);
  }
}

// The reply kind proto/README.md documents for each request the dispatcher answers.
flocke::proto::Response::KindCase documented_reply(flocke::proto::Request::KindCase kind) {
  using Q = flocke::proto::Request;
  using A = flocke::proto::Response;
  switch (kind) {
    case Q::kServerStatus: return A::kServerStatus;
    case Q::kCreateBrain: case Q::kShowBrain: return A::kBrain;
    case Q::kListBrains: return A::kBrains;
    case Q::kBrainLog: return A::kVersions;
    case Q::kDiff: return A::kDiff;
    case Q::kTag: case Q::kRollback: case Q::kUndo: return A::kRef;
    case Q::kDeleteBrain: case Q::kGrant: case Q::kRevoke: case Q::kRemovePrincipal:
      return A::kDone;
    case Q::kImportBrain: case Q::kPush: return A::kPushed;
    case Q::kPull: return A::kPulled;
    case Q::kRefLog: return A::kRefLog;
    case Q::kStartSession: return A::kSessionStarted;
    case Q::kEndSession: case Q::kResumeSession: case Q::kShowSession: case Q::kStopSession:
    case Q::kWatchSession:
      return A::kSession;
    case Q::kListSessions: return A::kSessions;
    case Q::kExportSession: return A::kCsv;
    case Q::kReadFrames: return A::kFrames;
    case Q::kReadSeries: return A::kSeries;
    case Q::kReplaySession: return A::kReplay;
    case Q::kListRobots: return A::kRobots;
    case Q::kSubmitJob: case Q::kShowJob: case Q::kWatchJob: case Q::kCancelJob: return A::kJob;
    case Q::kListJobs: return A::kJobs;
    case Q::kAddPrincipal: case Q::kRotateToken: return A::kToken;
    case Q::kListPrincipals: return A::kPrincipals;
    case Q::kHello: case Q::kPing: case Q::kAppendFrames: case Q::KIND_NOT_SET: break;
  }
  return A::KIND_NOT_SET;  // the dispatcher refuses these
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);  // invalid UTF-8 is logged at every parse
  std::string dir = (std::filesystem::temp_directory_path() / "flocke-fuzz-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) fail("cannot make a temporary folder in " + dir);
  data_dir = dir;
  std::atexit([] { std::filesystem::remove_all(data_dir); });

  flocke::server::ServerConfig config;
  config.data_dir = data_dir;
  config.http.reset();
  context = new flocke::server::ServerContext(config, flocke::server::server_store_options());
  dispatcher = new flocke::server::RequestDispatcher(*context);

  must(kAdmin, add_principal(kAdmin.name, "user", "admin"));
  must(kAdmin, add_principal(kCallers[2].name, "user", "viewer"));
  restore_fixture();
  flocke::proto::Request session;
  session.mutable_start_session()->set_brain(kBrain);
  session.mutable_start_session()->set_kind("sim");
  must(kRobot, session);
  flocke::proto::Request job;
  job.mutable_submit_job()->set_brain(kBrain);
  job.mutable_submit_job()->set_steps(1000);
  must(kAdmin, job);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // FLOCKE_FUZZ_VERBOSE=1: one line per input, to see what a corpus reaches.
  static const bool verbose = std::getenv("FLOCKE_FUZZ_VERBOSE") != nullptr;
  if (size == 0) return 0;
  flocke::proto::Request request;
  if (!request.ParseFromArray(data + 1, static_cast<int>(size - 1))) return 0;
  const Caller& caller = kCallers[data[0] % 3];
  restore_fixture();
  try {
    if (request.has_hello()) dispatcher->authenticate(request.hello());
    const flocke::proto::Response response = dispatcher->handle(caller, request, {});
    // The connection frames every reply: it must serialise.
    std::string bytes;
    if (!response.SerializeToString(&bytes)) fail("a response does not serialise");
    // Every answer has the kind the docs give its request, also an empty list.
    if (response.kind_case() != documented_reply(request.kind_case()))
      fail("a reply of kind " + std::to_string(response.kind_case()) + " to " +
           request.ShortDebugString().substr(0, 200));
    if (verbose) std::fprintf(stderr, "%s: ok, %zu bytes\n", caller.name.c_str(), bytes.size());
  } catch (const flocke::Error& e) {
    // The expected refusal: the connection answers it with an ErrorReply.
    if (verbose) std::fprintf(stderr, "%s: %s\n", caller.name.c_str(), e.what());
  } catch (const std::exception& e) {
    fail(std::string("a ") + typeid(e).name() + " escaped (not a flocke::Error): " + e.what() +
         "\nrequest: " + request.ShortDebugString());
  }
  return 0;
}
