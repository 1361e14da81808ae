// Writes the seed corpora of the fuzz targets: one valid Request of every kind (for each
// caller) for fuzz_request_dispatcher, framed Envelope streams of every body kind, cut
// into pieces several ways, for fuzz_frame_decoder, and resends cut several ways for
// fuzz_frame_appends. Valid inputs get the fuzzer past the
// parsing into the handlers at once. The committed corpus/ was made with
//   build-fuzz/tests/fuzz/fuzz_make_seeds tests/fuzz/corpus
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "proto/api.pb.h"
#include "proto/framing.h"

namespace {

namespace fs = std::filesystem;
using flocke::proto::Envelope;
using flocke::proto::Request;

void write(const fs::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) {
    std::fprintf(stderr, "fuzz_make_seeds: cannot write %s\n", file.c_str());
    std::exit(1);
  }
}

// A small state: enough to reach the push and import checks, far from a real brain.
flocke::proto::BrainState tiny_state() {
  flocke::proto::BrainState s;
  s.set_format_version(1);
  s.set_topology_preset("freenove-560");
  s.set_topology_fingerprint(0x979ce60eb42316aaull);  // freenove-560's, so checks go deeper
  s.set_neuron_count(560);
  s.set_seed(1);
  s.set_cpg("sine");
  auto* t = s.add_tensors();
  t->set_name("neurons.v");
  for (int i = 0; i < 4; ++i) t->add_floats(-65.0f + i);
  return s;
}

// One request of every kind, on the fixture the dispatcher target sets up (brain rex,
// robot dog-1, session 1, job 1).
std::vector<std::pair<std::string, Request>> requests() {
  std::vector<std::pair<std::string, Request>> out;
  auto add = [&](const std::string& name, const std::function<void(Request&)>& fill) {
    Request r;
    fill(r);
    out.emplace_back(name, std::move(r));
  };
  add("hello", [](Request& r) {
    r.mutable_hello()->set_protocol_version(1);
    r.mutable_hello()->set_token(std::string(64, 'a'));
    r.mutable_hello()->set_client("fuzz 0.1.0");
  });
  add("ping", [](Request& r) { r.mutable_ping(); });
  add("server_status", [](Request& r) { r.mutable_server_status(); });
  add("create_brain", [](Request& r) {
    r.mutable_create_brain()->set_name("rex2");
    r.mutable_create_brain()->set_body("freenove");
    r.mutable_create_brain()->set_seed(7);
    r.mutable_create_brain()->set_cpg("freenove");
  });
  add("list_brains", [](Request& r) { r.mutable_list_brains(); });
  add("show_brain", [](Request& r) { r.mutable_show_brain()->set_name("rex"); });
  add("brain_log", [](Request& r) {
    r.mutable_brain_log()->set_brain("rex");
    r.mutable_brain_log()->set_limit(5);
  });
  add("diff", [](Request& r) {
    r.mutable_diff()->set_brain("rex");
    r.mutable_diff()->set_from("head");
    r.mutable_diff()->set_to("head");
  });
  add("tag", [](Request& r) {
    r.mutable_tag()->set_brain("rex");
    r.mutable_tag()->set_tag("v1");
  });
  add("rollback", [](Request& r) {
    r.mutable_rollback()->set_brain("rex");
    r.mutable_rollback()->set_target("head");
    r.mutable_rollback()->set_why("fuzz");
  });
  add("undo", [](Request& r) { r.mutable_undo()->set_brain("rex"); });
  add("delete_brain", [](Request& r) { r.mutable_delete_brain()->set_name("rex2"); });
  add("import_brain", [](Request& r) {
    r.mutable_import_brain()->set_name("imported");
    *r.mutable_import_brain()->mutable_state() = tiny_state();
  });
  add("pull", [](Request& r) { r.mutable_pull()->set_brain("rex"); });
  add("push", [](Request& r) {
    r.mutable_push()->set_brain("rex");
    *r.mutable_push()->mutable_state() = tiny_state();
    r.mutable_push()->set_parent("head");
    r.mutable_push()->set_session_id(1);
    r.mutable_push()->set_branch_on_conflict("lost");
  });
  add("ref_log", [](Request& r) { r.mutable_ref_log()->set_brain("rex"); });
  add("start_session", [](Request& r) {
    r.mutable_start_session()->set_brain("rex");
    r.mutable_start_session()->set_kind("hardware");
    r.mutable_start_session()->set_with_state(true);
  });
  add("append_frames", [](Request& r) {
    r.mutable_append_frames()->set_session_id(1);
    r.mutable_append_frames()->mutable_batch()->add_frames()->set_time_s(0.02);
  });
  add("end_session", [](Request& r) {
    r.mutable_end_session()->set_session_id(1);
    r.mutable_end_session()->set_summary_json("{\"steps\": 10}");
  });
  add("resume_session", [](Request& r) { r.mutable_resume_session()->set_session_id(1); });
  add("list_sessions", [](Request& r) {
    r.mutable_list_sessions()->set_brain("rex");
    r.mutable_list_sessions()->set_live_only(true);
  });
  add("show_session", [](Request& r) { r.mutable_show_session()->set_session_id(1); });
  add("export_session", [](Request& r) { r.mutable_export_session()->set_session_id(1); });
  add("stop_session", [](Request& r) {
    r.mutable_stop_session()->set_session_id(1);
    r.mutable_stop_session()->set_reason("fuzz");
  });
  add("watch_session", [](Request& r) { r.mutable_watch_session()->set_session_id(1); });
  add("submit_job", [](Request& r) {
    r.mutable_submit_job()->set_brain("rex");
    r.mutable_submit_job()->set_scene("wall");
    r.mutable_submit_job()->set_steps(500);
    r.mutable_submit_job()->add_without("vor");
  });
  add("list_jobs", [](Request& r) { r.mutable_list_jobs(); });
  add("show_job", [](Request& r) { r.mutable_show_job()->set_job_id(1); });
  add("watch_job", [](Request& r) { r.mutable_watch_job()->set_job_id(1); });
  add("cancel_job", [](Request& r) { r.mutable_cancel_job()->set_job_id(1); });
  add("add_principal", [](Request& r) {
    r.mutable_add_principal()->set_name("dog-2");
    r.mutable_add_principal()->set_kind("robot");
  });
  add("list_principals", [](Request& r) { r.mutable_list_principals(); });
  add("grant", [](Request& r) {
    r.mutable_grant()->set_name("dog-1");
    r.mutable_grant()->set_brain("rex");
  });
  add("revoke", [](Request& r) {
    r.mutable_revoke()->set_name("dog-1");
    r.mutable_revoke()->set_brain("rex");
  });
  add("rotate_token", [](Request& r) { r.mutable_rotate_token()->set_name("dog-1"); });
  add("remove_principal", [](Request& r) { r.mutable_remove_principal()->set_name("dog-2"); });
  return out;
}

// Envelopes of every body kind a connection or telemetry file carries.
std::vector<Envelope> envelopes() {
  std::vector<Envelope> out;
  std::uint64_t id = 1;
  for (const auto& [name, request] : requests()) {
    Envelope e;
    e.set_request_id(id++);
    *e.mutable_request() = request;
    out.push_back(std::move(e));
  }
  Envelope hello;
  hello.set_request_id(1);
  auto* reply = hello.mutable_response()->mutable_hello();
  reply->set_protocol_version(1);
  reply->set_principal("dog-1");
  reply->set_role("robot");
  reply->set_max_frame_bytes(64u << 20);
  out.push_back(hello);
  Envelope brain;
  brain.set_request_id(2);
  auto* b = brain.mutable_response()->mutable_brain();
  b->set_name("rex");
  (*b->mutable_refs())["head"] = std::string(64, 'f');
  (*b->mutable_refs())["v1"] = std::string(64, 'e');
  b->mutable_head()->set_id(std::string(64, 'f'));
  out.push_back(brain);
  Envelope pulled;
  pulled.set_request_id(3);
  *pulled.mutable_response()->mutable_pulled()->mutable_state() = tiny_state();
  out.push_back(pulled);
  Envelope error;
  error.set_request_id(4);
  error.mutable_error()->set_code(flocke::proto::NOT_FOUND);
  error.mutable_error()->set_message("no brain 'rex3'");
  out.push_back(error);
  Envelope frames;
  frames.set_request_id(5);
  auto* batch = frames.mutable_event()->mutable_frames();
  batch->set_first_sequence(10);
  for (int i = 0; i < 2; ++i) {
    auto* f = batch->add_frames();
    f->set_sequence(10 + i);
    for (int j = 0; j < 12; ++j) f->add_joint_angle_rad(0.1f * j);
  }
  out.push_back(frames);
  Envelope progress;
  progress.set_request_id(6);
  progress.mutable_event()->mutable_job_progress()->set_job_id(1);
  progress.mutable_event()->mutable_job_progress()->set_progress(0.5);
  out.push_back(progress);
  return out;
}

// The frame decoder's input: [k][k piece sizes][stream].
std::string decoder_input(const std::string& piece_sizes, const std::string& stream) {
  return std::string(1, static_cast<char>(piece_sizes.size())) + piece_sizes + stream;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds CORPUS_DIR (writes CORPUS_DIR/<target>/)\n");
    return 2;
  }
  const fs::path dispatcher_dir = fs::path(argv[1]) / "fuzz_request_dispatcher";
  const fs::path decoder_dir = fs::path(argv[1]) / "fuzz_frame_decoder";
  fs::create_directories(dispatcher_dir);
  fs::create_directories(decoder_dir);

  const char* callers[] = {"admin", "robot", "viewer"};  // byte 0 of the input, mod 3
  int written = 0;
  for (const auto& [name, request] : requests()) {
    for (int c = 0; c < 3; ++c) {
      write(dispatcher_dir / (name + "." + callers[c]),
            std::string(1, static_cast<char>(c)) + request.SerializeAsString());
      ++written;
    }
  }

  const std::vector<Envelope> all = envelopes();
  std::string stream;  // every envelope, one after the other
  for (std::size_t i = 0; i < all.size(); ++i) {
    std::string one;
    flocke::framing::append_record(all[i], one);
    write(decoder_dir / ("envelope-" + std::to_string(i)), decoder_input("", one));
    ++written;
    stream += one;
  }
  write(decoder_dir / "stream-whole", decoder_input("", stream));
  write(decoder_dir / "stream-bytes", decoder_input(std::string(1, '\1'), stream));
  write(decoder_dir / "stream-pieces", decoder_input(std::string("\3\0\7\4\xff", 5), stream));
  const std::string first = stream.substr(0, 40);
  write(decoder_dir / "cut-off", decoder_input(std::string("\2", 1), first));
  // A header over the 1 MiB cap, and a record that does not parse as an Envelope.
  write(decoder_dir / "too-large", decoder_input("", std::string("\x00\x20\x00\x01xx", 6)));
  write(decoder_dir / "corrupt", decoder_input("", std::string("\x00\x00\x00\x03\xff\xff\xff", 7)));
  written += 6;

  // Appends as [first][count - 1][which]: a batch, its resend, the same frames cut
  // otherwise, a gap filled across both sides, a changed frame.
  const fs::path appends_dir = fs::path(argv[1]) / "fuzz_frame_appends";
  fs::create_directories(appends_dir);
  const auto appends = [](std::initializer_list<int> bytes) {
    std::string out;
    for (int b : bytes) out += static_cast<char>(b);
    return out;
  };
  write(appends_dir / "resend", appends({0, 9, 0, 0, 9, 0}));
  write(appends_dir / "other-cuts", appends({0, 9, 0, 5, 9, 0, 2, 3, 0}));
  write(appends_dir / "gap-filled", appends({0, 4, 0, 10, 4, 0, 3, 9, 0}));
  write(appends_dir / "changed", appends({0, 9, 0, 4, 9, 4, 8, 4, 0}));
  write(appends_dir / "one-more", appends({0, 9, 0, 5, 5, 0}));  // a resend and one new frame
  written += 5;
  // HTTP requests as [caller byte][the request's bytes], for fuzz_http_api.
  const fs::path http_dir = fs::path(argv[1]) / "fuzz_http_api";
  fs::create_directories(http_dir);
  const auto http = [&](const char* name, char who, const std::string& request) {
    write(http_dir / name, std::string(1, who) + request);
    ++written;
  };
  const std::string host = "Host: 127.0.0.1\r\n";
  http("brains", 1, "GET /api/v1/brains HTTP/1.1\r\n" + host + "\r\n");
  http("brain", 2, "GET /api/v1/brains/rex HTTP/1.1\r\n" + host + "\r\n");
  http("versions", 3, "GET /api/v1/brains/rex/versions?limit=2 HTTP/1.1\r\n" + host + "\r\n");
  http("diff", 1, "GET /api/v1/brains/rex/diff?from=head&to=head HTTP/1.1\r\n" + host + "\r\n");
  http("series", 2,
       "GET /api/v1/sessions/1/series?buckets=10&columns=competence,command%5B2%5D HTTP/1.1\r\n" +
           host + "\r\n");
  http("frames", 1, "GET /api/v1/sessions/1/frames?from=3&limit=5 HTTP/1.1\r\n" + host + "\r\n");
  const auto post = [&](const char* name, char who, const std::string& target,
                        const std::string& body) {
    http(name, who,
         "POST " + target + " HTTP/1.1\r\n" + host + "Content-Type: application/json\r\n" +
             "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body);
  };
  post("tag", 1, "/api/v1/brains/rex/tag", R"({"tag":"best","target":"head"})");
  post("viewer-rollback", 2, "/api/v1/brains/rex/rollback", R"({"target":"head"})");
  post("job", 1, "/api/v1/jobs", R"({"brain":"rex","scene":"flat","steps":"100"})");
  post("login", 0, "/api/v1/login", R"({"token":"00"})");
  post("replay", 1, "/api/v1/sessions/1/replay", "{}");
  http("robots", 2, "GET /api/v1/robots HTTP/1.1\r\n" + host + "\r\n");
  std::printf("wrote %d seeds under %s\n", written, argv[1]);
  return 0;
}
