// flocke.connect and flocke.Client: every verb of client::Registry, with the GIL released
// while the wire works, answers as flocke.Records, states as flocke.State, frames as numpy
// structured arrays, and watches (live frames, a job's progress) as iterators.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>

#include "bindings.h"
#include "client/lib/registry.h"
#include "frame_table.h"
#include "proto/wire_defaults.h"
#include "records.h"

namespace flocke::python {
namespace {

namespace py = pybind11;
using client::Registry;
using RegistryPtr = std::shared_ptr<Registry>;
using StatePtr = std::shared_ptr<proto::BrainState>;

// The one repeated field of a list message (BrainList.brains, ...) as a list of Records.
py::object items_of(const google::protobuf::Message& list) {
  return to_record(list)[py::str(list.GetDescriptor()->field(0)->name())];
}

// Runs `call` with the GIL released and hands back what it returns (if anything).
template <class F>
auto unlocked(F&& call) {
  py::gil_scoped_release release;
  return call();
}

[[noreturn]] void raise_timeout(const std::string& message) {
  PyErr_SetString(PyExc_TimeoutError, message.c_str());
  throw py::error_already_set();
}

// A watch's events, queued by the link's thread and taken by Python's.
class WatchFeed {
 public:
  static client::ServerConnection::EventHandler handler_of(const std::shared_ptr<WatchFeed>& feed) {
    return [weak = std::weak_ptr<WatchFeed>(feed)](const proto::Event& event) {
      if (auto f = weak.lock()) f->push(event);
    };
  }
  // The next event, nullopt once the watch ended; Unavailable if the link is lost,
  // TimeoutError after `timeout_s` (< 0: no limit). Waits with the GIL released, in short
  // slices so Ctrl-C still interrupts it.
  std::optional<proto::Event> next(Registry& registry, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(timeout_s < 0 ? 1e9 : timeout_s));
    for (;;) {
      {
        py::gil_scoped_release release;
        std::unique_lock lock(mutex_);
        changed_.wait_for(lock, std::chrono::milliseconds(100),
                          [&] { return !events_.empty() || ended_; });
        if (!events_.empty()) {
          proto::Event e = std::move(events_.front());
          events_.pop_front();
          return e;
        }
        if (ended_) return std::nullopt;
      }
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!registry.connection().alive())
        throw Error(ErrorKind::kUnavailable, "the link to the server was lost during the watch");
      if (std::chrono::steady_clock::now() >= deadline)
        raise_timeout("nothing arrived in " + std::to_string(timeout_s) + " s");
    }
  }

 private:
  void push(const proto::Event& event) {
    std::lock_guard lock(mutex_);
    if (event.has_watch_ended())
      ended_ = true;
    else
      events_.push_back(event);
    changed_.notify_all();
  }
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<proto::Event> events_;
  bool ended_ = false;
};

// client.live(session): the live session's frames, one numpy record each, until it ends.
struct LiveFrames {
  RegistryPtr registry;
  std::shared_ptr<WatchFeed> feed;
  double timeout_s;
  proto::FrameBatch pending;
  int next_index = 0;
  std::uint64_t skipped = 0;

  py::object next() {
    while (next_index >= pending.frames_size()) {
      auto event = feed->next(*registry, timeout_s);
      if (!event) throw py::stop_iteration();
      if (event->has_frames()) {
        pending = std::move(*event->mutable_frames());
        next_index = 0;
      } else if (event->kind_case() == proto::Event::kSkippedFrames) {
        skipped += event->skipped_frames();
      }
    }
    FrameTable one;
    one.add(pending.frames(next_index++));
    return one.to_numpy()[py::int_(0)];
  }
};

// client.watch(job): the job's progress Records until it ends.
struct JobProgress {
  RegistryPtr registry;
  std::shared_ptr<WatchFeed> feed;
  double timeout_s;

  py::object next() {
    for (;;) {
      auto event = feed->next(*registry, timeout_s);
      if (!event) throw py::stop_iteration();
      if (event->has_job_progress()) return to_record(event->job_progress());
    }
  }
};

RegistryPtr connect(std::optional<std::string> server, std::optional<std::string> token,
                    const std::string& data_dir, bool tls, const std::string& tls_ca,
                    double timeout_s) {
  client::ConnectOptions o;
  o.server = server && !server->empty() ? *server : client::default_server();
  o.token = token && !token->empty() ? *token : client::default_token(data_dir);
  if (o.token.empty())
    throw Error(ErrorKind::kUnauthenticated,
                "no token: pass token=, set FLOCKE_TOKEN, or run where " + data_dir +
                    "/admin.token is (the local server's admin)");
  o.client_name = "flocke-python";
  o.tls = tls;
  o.tls_ca = tls_ca;
  o.request_timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
  return unlocked([&] { return std::make_shared<Registry>(Registry::connect(o)); });
}

}  // namespace

void bind_client(py::module_& m) {
  m.attr("DEFAULT_SERVER") = wire::kDefaultServer;
  m.def("connect", &connect, py::arg("server") = py::none(), py::arg("token") = py::none(),
        py::arg("data_dir") = "flocke-data", py::arg("tls") = false, py::arg("tls_ca") = "",
        py::arg("timeout_s") = 60.0, R"(A Client on flocke-server, by the CLI's rules: `server`
else $FLOCKE_SERVER else 127.0.0.1:7433; `token` else $FLOCKE_TOKEN else
<data_dir>/admin.token (the local server's admin). Raises Unavailable when the server
cannot be reached and Unauthorized for a token it does not know.)");
  m.def("frame_dtype", &FrameTable::dtype, "The numpy dtype of a frame record (frames(), live()).");

  py::class_<LiveFrames>(m, "LiveFrames", "Iterator over a live session's frames (Client.live).")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &LiveFrames::next)
      .def_readonly("skipped", &LiveFrames::skipped,
                    "Frames the server skipped for a slow reader.");
  py::class_<JobProgress>(m, "JobProgress", "Iterator over a job's progress (Client.watch).")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &JobProgress::next);

  py::class_<Registry, RegistryPtr> c(m, "Client", R"(One authenticated link to flocke-server
(flocke.connect makes one). Every call raises a flocke.Error subclass for its cause.)");
  c.def_property_readonly(
       "whoami", [](Registry& r) { return to_record(r.hello()); },
       "The server's Hello answer: principal, role, server, limits.")
      .def("ping", [](Registry& r) { unlocked([&] { r.ping(); }); })
      .def("status",
           [](Registry& r) { return to_record(unlocked([&] { return r.server_status(); })); })
      .def(
          "close", [](Registry& r) { r.connection().close(); }, "Closes the link.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](Registry& r, py::args) { r.connection().close(); });

  // Brains and versions.
  c.def(
       "create_brain",
       [](Registry& r, const std::string& name, const std::string& body, const std::string& preset,
          std::uint64_t seed, const std::string& cpg) {
         client::NewBrain b(name, body);
         b.preset = preset, b.seed = seed, b.cpg = cpg;
         return to_record(unlocked([&] { return r.create_brain(b); }));
       },
       py::arg("name"), py::arg("body") = "freenove", py::arg("preset") = "", py::arg("seed") = 0,
       py::arg("cpg") = "", "A new brain with a fresh version at head.")
      .def("brains", [](Registry& r) { return items_of(unlocked([&] { return r.brains(); })); })
      .def(
          "brain",
          [](Registry& r, const std::string& name) {
            return to_record(unlocked([&] { return r.brain(name); }));
          },
          py::arg("name"))
      .def(
          "delete_brain",
          [](Registry& r, const std::string& name) { unlocked([&] { r.delete_brain(name); }); },
          py::arg("name"))
      .def(
          "log",
          [](Registry& r, const std::string& brain, std::uint32_t limit) {
            return items_of(unlocked([&] { return r.log(brain, limit); }));
          },
          py::arg("brain"), py::arg("limit") = 0, "Versions, newest first (limit 0 = all).")
      .def(
          "diff",
          [](Registry& r, const std::string& brain, const std::string& a, const std::string& b) {
            return to_record(unlocked([&] { return r.diff(brain, a, b); }));
          },
          py::arg("brain"), py::arg("from_spec"), py::arg("to_spec"),
          "What learning changed between two versions, by population and synapse group.")
      .def(
          "tag",
          [](Registry& r, const std::string& brain, const std::string& tag,
             const std::string& target) {
            return to_record(unlocked([&] { return r.tag(brain, tag, target); }));
          },
          py::arg("brain"), py::arg("tag"), py::arg("target") = "")
      .def(
          "rollback",
          [](Registry& r, const std::string& brain, const std::string& target,
             const std::string& ref, const std::string& why) {
            return to_record(unlocked([&] { return r.rollback(brain, target, ref, why); }));
          },
          py::arg("brain"), py::arg("target"), py::arg("ref") = "", py::arg("why") = "")
      .def(
          "undo",
          [](Registry& r, const std::string& brain, const std::string& ref) {
            return to_record(unlocked([&] { return r.undo(brain, ref); }));
          },
          py::arg("brain"), py::arg("ref") = "")
      .def(
          "ref_log",
          [](Registry& r, const std::string& brain, const std::string& ref) {
            return items_of(unlocked([&] { return r.ref_log(brain, ref); }));
          },
          py::arg("brain"), py::arg("ref") = "")
      .def(
          "pull",
          [](Registry& r, const std::string& brain, const std::string& spec) {
            auto pulled = unlocked([&] { return r.pull(brain, spec); });
            py::object state =
                py::cast(std::make_shared<proto::BrainState>(std::move(*pulled.mutable_state())));
            state.attr("version") = to_record(pulled.version());
            return state;
          },
          py::arg("brain"), py::arg("spec") = "",
          "A version's State (spec: id, prefix, ref or ref~N; \"\" = head); state.version is it.")
      .def(
          "push",
          [](Registry& r, const std::string& brain, py::object state_object,
             std::optional<std::string> parent, const std::string& message,
             const std::string& branch, const std::string& branch_on_conflict) {
            if (!py::isinstance<proto::BrainState>(state_object))
              throw py::type_error(
                  "push takes a flocke.State (pull(), State.read(), Brain.state()), not " +
                  py::str(py::type::of(state_object).attr("__name__")).cast<std::string>());
            const StatePtr state = state_object.cast<StatePtr>();
            if (!parent) {  // a pulled state grew from its own version
              parent = py::hasattr(state_object, "version")
                           ? state_object.attr("version")["id"].cast<std::string>()
                           : "";
            }
            client::Push p(brain, *state, *parent);
            p.message = message, p.branch = branch, p.branch_on_conflict = branch_on_conflict;
            return to_record(unlocked([&] { return r.push(p); }));
          },
          py::arg("brain"), py::arg("state"), py::arg("parent") = py::none(),
          py::arg("message") = "", py::arg("branch") = "", py::arg("branch_on_conflict") = "",
          R"(Pushes a state as a new version on `parent` (default: the version it was pulled as).
Raises Conflict when the ref moved on since, unless branch_on_conflict names a ref to keep it.)")
      .def(
          "import_brain",
          [](Registry& r, const std::string& name, const proto::BrainState& state,
             const std::string& body, const std::string& message) {
            return to_record(unlocked([&] { return r.import_brain(name, state, body, message); }));
          },
          py::arg("name"), py::arg("state"), py::arg("body") = "", py::arg("message") = "");

  // Sessions.
  c.def(
       "sessions",
       [](Registry& r, const std::string& brain, const std::string& robot, bool live_only,
          std::uint32_t limit) {
         client::SessionQuery q;
         q.brain = brain, q.robot = robot, q.live_only = live_only, q.limit = limit;
         return items_of(unlocked([&] { return r.sessions(q); }));
       },
       py::arg("brain") = "", py::arg("robot") = "", py::arg("live_only") = false,
       py::arg("limit") = 0, "Sessions, newest first (limit 0 = 100).")
      .def(
          "session",
          [](Registry& r, std::int64_t id) {
            return to_record(unlocked([&] { return r.session(id); }));
          },
          py::arg("session_id"))
      .def(
          "stop_session",
          [](Registry& r, std::int64_t id, const std::string& reason) {
            return to_record(unlocked([&] { return r.stop_session(id, reason); }));
          },
          py::arg("session_id"), py::arg("reason") = "")
      .def(
          "export_csv",
          [](Registry& r, std::int64_t id) { return unlocked([&] { return r.export_csv(id); }); },
          py::arg("session_id"), "The session's frames as the CSV `flocke session export` writes.")
      .def(
          "frames",
          [](Registry& r, std::int64_t id, std::uint32_t page_frames) {
            FrameTable table;
            unlocked([&] {
              table.reserve(
                  static_cast<std::size_t>(std::max<std::int64_t>(0, r.session(id).frame_count())));
              r.every_frame(
                  id, [&](const proto::Frame& f) { table.add(f); }, page_frames);
            });
            return table.to_numpy();
          },
          py::arg("session_id"), py::arg("page_frames") = wire::kMaxReadFrames,
          "Every stored frame as a numpy structured array (flocke.frame_dtype()), read in pages "
          "of page_frames (the server's most by default).")
      .def(
          "replay",
          [](Registry& r, std::int64_t id) {
            return to_record(unlocked([&] { return r.replay(id); }));
          },
          py::arg("session_id"),
          "Replays the session on the server: bit_exact and where it differs.")
      .def(
          "live",
          [](RegistryPtr r, std::int64_t id, std::optional<double> timeout_s) {
            LiveFrames live{r, std::make_shared<WatchFeed>(), timeout_s.value_or(-1), {}, 0, 0};
            unlocked([&] { return r->watch_session(id, WatchFeed::handler_of(live.feed)); });
            return live;
          },
          py::arg("session_id"), py::arg("timeout_s") = py::none(),
          "Iterator over a live session's frames as they arrive (numpy records), until it ends; "
          "TimeoutError if none comes within timeout_s.");

  // Training jobs.
  c.def(
       "submit",
       [](Registry& r, const std::string& brain, std::int64_t steps, const std::string& scene,
          std::uint64_t seed, const std::string& base, bool fresh,
          const std::vector<std::string>& without, const std::string& course) {
         client::JobSpec j(brain, steps);
         j.scene = scene, j.seed = seed, j.base = base, j.fresh = fresh, j.without = without;
         j.course = course;
         return to_record(unlocked([&] { return r.submit_job(j); }));
       },
       py::arg("brain"), py::arg("steps"), py::arg("scene") = "", py::arg("seed") = 0,
       py::arg("base") = "", py::arg("fresh") = false,
       py::arg("without") = std::vector<std::string>{}, py::arg("course") = "",
       "Queues a MuJoCo training job on the server; its result is pushed as a new version.")
      .def("jobs", [](Registry& r) { return items_of(unlocked([&] { return r.jobs(); })); })
      .def(
          "job",
          [](Registry& r, std::int64_t id) {
            return to_record(unlocked([&] { return r.job(id); }));
          },
          py::arg("job_id"))
      .def(
          "cancel",
          [](Registry& r, std::int64_t id) {
            return to_record(unlocked([&] { return r.cancel_job(id); }));
          },
          py::arg("job_id"))
      .def(
          "watch",
          [](RegistryPtr r, std::int64_t id, std::optional<double> timeout_s) {
            JobProgress progress{r, std::make_shared<WatchFeed>(), timeout_s.value_or(-1)};
            unlocked([&] { return r->watch_job(id, WatchFeed::handler_of(progress.feed)); });
            return progress;
          },
          py::arg("job_id"), py::arg("timeout_s") = py::none(),
          "Iterator over a job's progress Records until it ends (then job() has its result).");

  // Robots and users.
  c.def(
       "add_principal",
       [](Registry& r, const std::string& name, const std::string& kind, const std::string& role) {
         return unlocked([&] { return r.add_principal(name, kind, role); });
       },
       py::arg("name"), py::arg("kind"), py::arg("role") = "",
       "A robot or user (kind); returns its token, shown once.")
      .def("principals",
           [](Registry& r) { return items_of(unlocked([&] { return r.principals(); })); })
      .def("robots", [](Registry& r) { return items_of(unlocked([&] { return r.robots(); })); })
      .def(
          "grant",
          [](Registry& r, const std::string& name, const std::string& brain) {
            unlocked([&] { r.grant(name, brain); });
          },
          py::arg("name"), py::arg("brain"))
      .def(
          "revoke",
          [](Registry& r, const std::string& name, const std::string& brain) {
            unlocked([&] { r.revoke(name, brain); });
          },
          py::arg("name"), py::arg("brain"))
      .def(
          "rotate_token",
          [](Registry& r, const std::string& name) {
            return unlocked([&] { return r.rotate_token(name); });
          },
          py::arg("name"))
      .def(
          "remove_principal",
          [](Registry& r, const std::string& name) { unlocked([&] { r.remove_principal(name); }); },
          py::arg("name"));
}

}  // namespace flocke::python
