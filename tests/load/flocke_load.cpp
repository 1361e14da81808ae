// flocke-load: many simulated robots against one flocke-server. Each robot has its own
// TCP connection: Hello, StartSession, then frames at its rate, sent in AppendFrames
// batches at their scheduled times with at most --window unacknowledged, then EndSession
// and ShowSession to read what the server stored. It reports frames sent, acked and
// stored (lost and doubled), batch-ack latency, the achieved ingest rate, errors by
// kind, how late robots fell behind their schedule, and the server's CPU and RSS from
// /proc. It measures; only --check turns the correctness figures into an exit code.
#include <poll.h>
#include <sys/resource.h>
#include <unistd.h>

#include <utility>  // before Boost 1.74 Asio, whose awaitable.hpp uses std::exchange

#include <boost/asio.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/redirect_error.hpp>
#include <boost/asio/use_awaitable.hpp>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "../server/raw_client.h"
#include "load_dashboard.h"
#include "proto/api.pb.h"
#include "proto/error.h"
#include "proto/framing.h"

namespace {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using Clock = std::chrono::steady_clock;
using Strand = asio::strand<asio::io_context::executor_type>;
using flocke::framing::append_record;
using flocke::framing::RecordReader;
namespace proto = flocke::proto;

double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

Clock::duration seconds_d(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

struct Options {
  std::string server = "127.0.0.1:7433";
  std::string token;
  std::string token_file;
  int robots = 500;
  double rate_hz = 50;
  int batch_frames = 10;
  double seconds = 60;
  std::string brain = "load";
  int window = 8;
  bool json = false;
  int server_pid = 0;
  int threads = 1;
  double spread_s = 1.0;       // robots' start times are spread over this
  double grace_s = 30;         // a robot this far behind its schedule's end stops sending
  double ack_timeout_s = 30;   // after the last batch, how long to wait for its acks
  double setup_timeout_s = 120;
  int silent_watchers = 0;  // connections that watch the sessions and never read
  int dashboards = 0;       // browsers' live dashboards, each watching one session
  std::string http;         // the server's HTTP port, HOST:PORT, for them
  double dashboard_poll_s = 10;  // how often each reads the fleet page's lists (the page: 10 s)
  bool check = false;
};

// ---- the server's CPU and memory, from /proc ----

struct ProcSample {
  bool ok = false;
  double cpu_s = 0;   // utime + stime
  double rss_mb = 0;  // VmRSS
};

ProcSample sample_process(int pid) {
  ProcSample s;
  if (pid <= 0) return s;
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return s;
  // The command name (field 2) may hold spaces; the fields after its ')' are fixed.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return s;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  // Field 3 (state) is the first after ')'; utime and stime are fields 14 and 15.
  unsigned long long utime = 0, stime = 0;
  for (int f = 3; f <= 15 && rest >> field; ++f) {
    if (f == 14) utime = std::stoull(field);
    if (f == 15) stime = std::stoull(field);
  }
  s.cpu_s = static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) {
      s.rss_mb = std::stod(line.substr(6)) / 1024.0;  // kB
      break;
    }
  }
  s.ok = true;
  return s;
}

// CPU seconds all processes of the machine spent busy (/proc/stat), so the report can say
// how much of the machine others (a compiler) took during the run.
double machine_busy_s() {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0,
                     steal = 0;
  if (!(stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal))
    return -1;
  return static_cast<double>(user + nice + system + irq + softirq + steal) /
         static_cast<double>(sysconf(_SC_CLK_TCK));
}

// CPU seconds of each thread of `pid` (/proc/PID/task/TID/stat), so a run can show one
// thread saturated while the others idle.
std::map<int, double> thread_cpu_s(int pid) {
  std::map<int, double> out;
  if (pid <= 0) return out;
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    std::string field;
    unsigned long long utime = 0, stime = 0;
    for (int f = 3; f <= 15 && rest >> field; ++f) {
      if (f == 14) utime = std::stoull(field);
      if (f == 15) stime = std::stoull(field);
    }
    try {
      out[std::stoi(entry.path().filename().string())] =
          static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
    } catch (const std::exception&) {
    }
  }
  return out;
}

double self_cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e6;
}

// ---- what one robot measured ----

struct RobotStats {
  bool connected = false;  // Hello and StartSession answered
  bool ended = false;      // EndSession answered
  bool shown = false;      // ShowSession answered
  std::int64_t session = 0;
  std::uint64_t frames_planned = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_acked = 0;        // acks with stored = true
  std::uint64_t frames_acked_again = 0;  // acks with stored = false (we never resend)
  std::uint64_t frames_refused = 0;      // answered with an ErrorReply
  std::uint64_t frames_unanswered = 0;   // sent, no answer by the end
  std::uint64_t frames_unsent = 0;       // the robot fell too far behind to send them
  std::int64_t frames_stored = -1;       // ShowSession.frame_count
  std::uint64_t batches_sent = 0;
  std::uint64_t events = 0;
  int reconnects = 0;  // links lost: attempts to connect again to end the session
  double max_late_s = 0;  // worst lateness of a batch against its schedule
  double end_late_s = 0;  // lateness of the last batch sent
  Clock::time_point first_send{};
  Clock::time_point last_ack{};
  std::vector<float> latency_ms;
  std::map<std::string, std::uint64_t> errors;
  std::map<std::string, std::string> error_examples;  // the first message of each kind
};

// ---- shared by every robot: the start signal and the per-second ingest count ----

class Robot;

struct Run {
  Options options;
  asio::io_context io;
  tcp::endpoint endpoint;
  Strand coordinator{asio::make_strand(io)};
  asio::steady_timer sampler{coordinator};
  asio::steady_timer setup_deadline{coordinator};
  std::vector<std::shared_ptr<Robot>> robots;
  std::vector<std::atomic<std::uint64_t>> acked_per_second;  // by second since t0
  Clock::time_point program_start = Clock::now();
  Clock::time_point t0{};  // written on the coordinator before any robot is told to go
  Clock::time_point setup_done{};
  Clock::time_point sending_done{};
  int settled = 0;       // robots past setup (in a session or failed)
  int finished = 0;      // robots past their last ack
  int closed = 0;        // robots done with everything
  bool started = false;  // go was given
  bool stopped_sampling = false;
  std::vector<ProcSample> samples;
  ProcSample cpu_at_t0, cpu_at_end;
  double self_cpu_at_t0 = 0, self_cpu_at_end = 0;
  double machine_at_t0 = 0, machine_at_end = 0;
  std::map<int, double> threads_at_t0, threads_at_end;
  std::size_t frame_bytes = 0, batch_bytes = 0;
  // Watchers of the robots' sessions that never read (a viewer must never slow a robot).
  std::vector<std::unique_ptr<flocke::testing::RawClient>> silent_watchers;
  int silent_watching = 0;  // those whose WatchSession was answered
  std::vector<std::unique_ptr<flocke::load::Dashboard>> dashboards;

  explicit Run(Options o) : options(std::move(o)) {}

  void robot_settled(int robot);
  void open_silent_watchers();
  void open_dashboards();
  void robot_finished(bool streamed);
  void robot_closed();
  void give_go();
  void sample();
};

// ---- one simulated robot ----

class Robot : public std::enable_shared_from_this<Robot> {
 public:
  Robot(Run& run, int index)
      : run_(run),
        index_(index),
        strand_(asio::make_strand(run.io)),
        socket_(strand_),
        wake_(strand_),
        schedule_(strand_) {}

  void start() {
    asio::co_spawn(strand_, [self = shared_from_this()] { return self->live(); }, asio::detached);
  }
  // From the coordinator: the run begins; this robot's first frame is at `start`.
  void go(Clock::time_point start) {
    asio::post(strand_, [self = shared_from_this(), start] {
      self->start_at_ = start;
      self->go_ = true;
      self->wake_.cancel();
    });
  }
  const RobotStats& stats() const { return stats_; }

 private:
  struct Pending {
    bool batch = false;
    Clock::time_point sent{};
    std::uint64_t first = 0;
    std::uint32_t count = 0;
  };

  void error(const std::string& kind, const std::string& message = {}) {
    if (++stats_.errors[kind] == 1 && !message.empty()) stats_.error_examples[kind] = message;
  }

  // Waits until `ready()` holds (re-checked whenever the reader or the coordinator wakes
  // us) or `deadline` passes; false on the deadline.
  template <class Ready>
  asio::awaitable<bool> wait_for(Ready ready, Clock::time_point deadline) {
    while (!ready()) {
      if (Clock::now() >= deadline) co_return false;
      wake_.expires_at(deadline);
      boost::system::error_code ec;
      co_await wake_.async_wait(asio::redirect_error(asio::use_awaitable, ec));
    }
    co_return true;
  }

  asio::awaitable<bool> write(const proto::Envelope& envelope) {
    out_.clear();
    append_record(envelope, out_);
    boost::system::error_code ec;
    co_await asio::async_write(socket_, asio::buffer(out_),
                               asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      if (!link_down_) error("write failed", ec.message());
      link_down_ = true;
      boost::system::error_code ignored;
      socket_.close(ignored);  // the reader ends too
      co_return false;
    }
    co_return true;
  }

  // One request and its answer (a Response or an ErrorReply), or nullopt when the link
  // went down or nothing came within `timeout` (counted under `what`).
  asio::awaitable<std::optional<proto::Envelope>> call(proto::Request request,
                                                       const std::string& what,
                                                       double timeout_s = 60) {
    const std::uint64_t id = next_id_++;
    proto::Envelope envelope;
    envelope.set_request_id(id);
    *envelope.mutable_request() = std::move(request);
    pending_[id] = Pending{};
    if (!co_await write(envelope)) {
      pending_.erase(id);
      error(what + ": link lost");
      co_return std::nullopt;
    }
    const bool answered = co_await wait_for([&] { return answers_.count(id) || link_down_; },
                                            Clock::now() + seconds_d(timeout_s));
    auto it = answers_.find(id);
    if (it == answers_.end()) {
      pending_.erase(id);
      error(what + (answered ? ": link lost" : ": no answer in time"));
      co_return std::nullopt;
    }
    proto::Envelope answer = std::move(it->second);
    answers_.erase(it);
    if (answer.has_error()) {
      error(what + ": " + proto::ErrorCode_Name(answer.error().code()), answer.error().message());
      co_return std::nullopt;
    }
    co_return answer;
  }

  asio::awaitable<void> read_loop() {
    auto self = shared_from_this();  // the reader keeps the robot alive
    reader_running_ = true;
    std::array<std::uint8_t, 8192> buffer;
    proto::Envelope envelope;
    for (;;) {
      boost::system::error_code ec;
      const std::size_t n = co_await socket_.async_read_some(
          asio::buffer(buffer), asio::redirect_error(asio::use_awaitable, ec));
      if (!ec) {
        try {
          reader_.feed({buffer.data(), n});
          while (reader_.next(envelope)) on_envelope(envelope);
          continue;
        } catch (const std::exception& e) {
          if (!link_down_) error("a bad frame from the server", e.what());
          boost::system::error_code ignored;
          socket_.close(ignored);
        }
      } else if (!closing_ && !link_down_) {
        // The server closed (or reset) while we still expected something of it.
        error(pending_.empty() ? "link closed by the server"
                               : "link closed by the server with requests open",
              ec.message());
      }
      link_down_ = true;
      reader_running_ = false;
      wake_.cancel();
      co_return;
    }
  }

  void on_envelope(proto::Envelope& envelope) {
    if (envelope.has_event()) {
      ++stats_.events;
      return;
    }
    const auto it = pending_.find(envelope.request_id());
    if (it == pending_.end()) {
      error("answer to no open request");
      return;
    }
    const Pending p = it->second;
    pending_.erase(it);
    if (!p.batch) {
      answers_.emplace(envelope.request_id(), std::move(envelope));
      wake_.cancel();
      return;
    }
    --inflight_;
    const auto now = Clock::now();
    if (envelope.has_error()) {
      stats_.frames_refused += p.count;
      error("AppendFrames: " + proto::ErrorCode_Name(envelope.error().code()),
            envelope.error().message());
    } else if (!envelope.response().has_frames_ack()) {
      stats_.frames_refused += p.count;
      error("AppendFrames: answered with something other than FramesAck");
    } else {
      const auto& ack = envelope.response().frames_ack();
      if (ack.session_id() != stats_.session || ack.first_sequence() != p.first ||
          ack.frame_count() != p.count) {
        error("FramesAck for other frames than the batch sent");
      }
      if (ack.stored()) {
        stats_.frames_acked += p.count;
      } else {
        stats_.frames_acked_again += p.count;  // nothing is ever resent: a double
      }
      stats_.latency_ms.push_back(
          static_cast<float>(std::chrono::duration<double, std::milli>(now - p.sent).count()));
      stats_.last_ack = now;
      if (go_) {
        const auto second = static_cast<std::size_t>(std::max(0.0, seconds_between(run_.t0, now)));
        if (second < run_.acked_per_second.size())
          run_.acked_per_second[second].fetch_add(p.count, std::memory_order_relaxed);
      }
    }
    wake_.cancel();
  }

  void fill_frame(proto::Frame& f, std::uint64_t sequence) {
    // A plausible walking robot: every field a real one fills, so the size is realistic.
    const double rate = run_.options.rate_hz;
    const double t = static_cast<double>(sequence) / rate;
    const float w = static_cast<float>(2.0 * std::numbers::pi * 1.5 * t) + phase_;
    f.set_sequence(sequence);
    f.set_time_s(t);
    f.clear_joint_angle_rad();
    f.clear_command();
    for (int j = 0; j < 12; ++j) {
      const float s = std::sin(w + 0.52f * static_cast<float>(j));
      f.add_joint_angle_rad(0.35f * s + 0.05f * static_cast<float>(j % 3));
      f.add_command(0.8f * std::cos(w + 0.52f * static_cast<float>(j)));
    }
    f.set_roll_rad(0.03f * std::sin(w));
    f.set_pitch_rad(0.02f * std::cos(w));
    f.set_yaw_rad(0.001f * static_cast<float>(t));
    f.set_gyro_x_rad_s(0.2f * std::cos(w));
    f.set_gyro_y_rad_s(-0.1f * std::sin(w));
    f.set_gyro_z_rad_s(0.01f);
    f.set_upright(0.98f);
    f.set_range_m(1.2f + 0.1f * std::sin(0.1f * static_cast<float>(t)));
    f.set_competence(0.7f);
    f.set_cpg_weight(0.4f);
    f.set_dopamine(0.1f * std::sin(w * 0.1f));
    f.set_firing_fraction(0.04f);
    f.set_reward(0.01f);
    f.set_norepinephrine(0.2f);
    f.set_mean_abs_correction(0.05f + 0.01f * std::sin(w));
    f.set_steer(0.1f * std::sin(0.05f * static_cast<float>(t)));
    f.set_x_m(0.1f * static_cast<float>(t));
    f.set_y_m(0.02f * std::sin(0.3f * static_cast<float>(t)) + 0.001f);
  }

  // The batch of frames [first, first + count) as an AppendFrames envelope.
  void build_batch(proto::Envelope& envelope, std::uint64_t id, std::uint64_t first,
                   std::uint32_t count) {
    envelope.set_request_id(id);
    auto* append = envelope.mutable_request()->mutable_append_frames();
    append->set_session_id(stats_.session);
    auto* batch = append->mutable_batch();
    batch->set_first_sequence(first);
    auto* frames = batch->mutable_frames();
    while (frames->size() > static_cast<int>(count)) frames->RemoveLast();
    while (frames->size() < static_cast<int>(count)) frames->Add();
    for (std::uint32_t i = 0; i < count; ++i) fill_frame(*frames->Mutable(static_cast<int>(i)), first + i);
  }

  asio::awaitable<bool> connect_and_hello() {
    const Options& o = run_.options;
    boost::system::error_code ec;
    co_await socket_.async_connect(run_.endpoint, asio::redirect_error(asio::use_awaitable, ec));
    if (ec) {
      error("connect failed", ec.message());
      co_return false;
    }
    socket_.set_option(tcp::no_delay(true), ec);
    asio::co_spawn(strand_, [self = shared_from_this()] { return self->read_loop(); },
                   asio::detached);
    proto::Request hello;
    hello.mutable_hello()->set_protocol_version(proto::PROTOCOL_VERSION);
    hello.mutable_hello()->set_token(o.token);
    hello.mutable_hello()->set_client("flocke-load robot " + std::to_string(index_));
    auto reply = co_await call(std::move(hello), "Hello");
    if (!reply) co_return false;
    heartbeat_s_ = std::max<std::uint32_t>(1, reply->response().hello().heartbeat_s());
    co_return true;
  }

  asio::awaitable<bool> setup() {
    if (!co_await connect_and_hello()) co_return false;
    proto::Request start;
    start.mutable_start_session()->set_brain(run_.options.brain);
    start.mutable_start_session()->set_kind("sim");
    auto reply = co_await call(std::move(start), "StartSession");
    if (!reply) co_return false;
    stats_.session = reply->response().session_started().session().id();
    co_return true;
  }

  // After a lost link: a new connection, only to end the session and read what the
  // server stored (frames never acked are not resent: missing, they count as lost).
  asio::awaitable<bool> reconnect() {
    boost::system::error_code ignored;
    socket_.close(ignored);
    co_await wait_for([&] { return !reader_running_; }, Clock::now() + std::chrono::seconds(10));
    if (reader_running_) co_return false;
    socket_ = tcp::socket(strand_);
    reader_ = RecordReader();
    pending_.clear();
    answers_.clear();
    inflight_ = 0;
    link_down_ = false;
    ++stats_.reconnects;
    co_return co_await connect_and_hello();
  }

  asio::awaitable<void> live() {
    auto self = shared_from_this();
    phase_ = 0.37f * static_cast<float>(index_);
    const bool ok = co_await setup();
    stats_.connected = ok;
    asio::post(run_.coordinator, [&run = run_, i = index_] { run.robot_settled(i); });
    if (ok) {
      // Until the coordinator says go, ping often enough that the server's idle timeout
      // (twice the heartbeat) never closes us while the other robots connect.
      while (!go_ && !link_down_) {
        const bool went = co_await wait_for([&] { return go_ || link_down_; },
                                            Clock::now() + std::chrono::seconds(heartbeat_s_));
        if (went) break;
        proto::Request ping;
        ping.mutable_ping();
        if (!co_await call(std::move(ping), "Ping")) break;
      }
      if (go_ && !link_down_) {
        streamed_ = true;
        co_await stream();
      }
    }
    done_sending_ = true;
    asio::post(run_.coordinator, [&run = run_, streamed = streamed_] { run.robot_finished(streamed); });
    if (ok) {
      bool linked = !link_down_;
      if (!linked) linked = co_await reconnect();
      if (linked) co_await finish();
    }
    closing_ = true;
    boost::system::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    asio::post(run_.coordinator, [&run = run_] { run.robot_closed(); });
  }

  // The frames at the robot's rate, a batch every batch_frames frames, at most `window`
  // unacknowledged. Behind schedule (window full, acks late) it sends the next batch as
  // soon as the window has room: it catches up by at most `window` batches in a burst,
  // and never sends after the grace period.
  asio::awaitable<void> stream() {
    const Options& o = run_.options;
    const auto total = static_cast<std::uint64_t>(std::llround(o.rate_hz * o.seconds));
    stats_.frames_planned = total;
    const Clock::time_point give_up = run_.t0 + seconds_d(o.spread_s + o.seconds + o.grace_s);
    proto::Envelope envelope;
    std::uint64_t first = 0;
    for (std::uint64_t b = 0; first < total; ++b) {
      const auto count =
          static_cast<std::uint32_t>(std::min<std::uint64_t>(o.batch_frames, total - first));
      // The batch is complete when its last frame has been produced.
      const Clock::time_point due =
          start_at_ + seconds_d((static_cast<double>(first + count)) / o.rate_hz);
      if (Clock::now() < due) {
        schedule_.expires_at(due);
        boost::system::error_code ec;
        co_await schedule_.async_wait(asio::redirect_error(asio::use_awaitable, ec));
      }
      const bool room = co_await wait_for(
          [&] { return inflight_ < o.window || link_down_; }, give_up);
      if (link_down_) break;
      if (!room) {
        error("gave up: still behind schedule after the grace period");
        break;
      }
      const auto now = Clock::now();
      const double late = seconds_between(due, now);
      stats_.max_late_s = std::max(stats_.max_late_s, late);
      stats_.end_late_s = std::max(0.0, late);
      const std::uint64_t id = next_id_++;
      build_batch(envelope, id, first, count);
      if (b == 0) {
        stats_.first_send = now;
        if (index_ == 0) {
          run_.frame_bytes = envelope.request().append_frames().batch().frames(0).ByteSizeLong();
          run_.batch_bytes = envelope.ByteSizeLong();
        }
      }
      pending_[id] = Pending{true, now, first, count};
      ++inflight_;
      if (!co_await write(envelope)) {
        pending_.erase(id);
        --inflight_;
        break;
      }
      stats_.frames_sent += count;
      ++stats_.batches_sent;
      first += count;
    }
    stats_.frames_unsent = total - first;
    // Every ack of what was sent, or the timeout.
    const bool all = co_await wait_for([&] { return inflight_ == 0 || link_down_; },
                                       Clock::now() + seconds_d(o.ack_timeout_s));
    if (!all && !link_down_) error("acks missing after --ack-timeout");
    for (const auto& [id, p] : pending_)
      if (p.batch) stats_.frames_unanswered += p.count;
  }

  asio::awaitable<void> finish() {
    proto::Request end;
    end.mutable_end_session()->set_session_id(stats_.session);
    end.mutable_end_session()->set_summary_json("{\"load\":true}");
    stats_.ended = (co_await call(std::move(end), "EndSession")).has_value();
    proto::Request show;
    show.mutable_show_session()->set_session_id(stats_.session);
    auto reply = co_await call(std::move(show), "ShowSession");
    if (reply && reply->response().has_session()) {
      stats_.shown = true;
      stats_.frames_stored = reply->response().session().frame_count();
    }
  }

  Run& run_;
  int index_;
  Strand strand_;
  tcp::socket socket_;
  asio::steady_timer wake_;      // the sender waits on it; the reader and go() cancel it
  asio::steady_timer schedule_;  // the sender's next batch time
  RecordReader reader_;
  std::string out_;
  std::uint64_t next_id_ = 1;
  std::unordered_map<std::uint64_t, Pending> pending_;
  std::unordered_map<std::uint64_t, proto::Envelope> answers_;
  int inflight_ = 0;
  bool link_down_ = false;
  bool closing_ = false;
  bool done_sending_ = false;
  bool go_ = false;
  bool reader_running_ = false;
  bool streamed_ = false;
  Clock::time_point start_at_{};
  std::uint32_t heartbeat_s_ = 15;
  float phase_ = 0;
  RobotStats stats_;
};

// ---- the coordinator (its own strand) ----

void Run::robot_settled(int robot) {
  // A robot in its session after the setup deadline gave go starts at once.
  if (started) robots[robot]->go(Clock::now());
  if (++settled == static_cast<int>(robots.size())) give_go();
}

// --silent-watchers connections, each watching one robot's session in turn: Hello,
// WatchSession and its answer read, then nothing more is ever read (a 4 kB receive
// buffer, so the server feels it at once). Before go, so the run measures them watching.
void Run::open_silent_watchers() {
  if (options.silent_watchers <= 0 || robots.empty()) return;
  if (!endpoint.address().is_loopback()) {
    fmt::print(stderr, "flocke-load: --silent-watchers needs a server on 127.0.0.1; none opened\n");
    return;
  }
  for (int i = 0; i < options.silent_watchers; ++i) {
    const std::int64_t session = robots[static_cast<std::size_t>(i) % robots.size()]->stats().session;
    if (session == 0) continue;
    auto w = std::make_unique<flocke::testing::RawClient>(endpoint.port(), 4096);
    w->hello(options.token);
    const auto hello = w->read(std::chrono::seconds(10));
    if (!hello || !hello->response().has_hello()) continue;
    proto::Request watch;
    watch.mutable_watch_session()->set_session_id(session);
    w->send_request(2, watch);
    for (int tries = 0; tries < 100; ++tries) {
      const auto e = w->read(std::chrono::seconds(10));
      if (!e) break;
      if (e->request_id() == 2 && !e->has_event()) {
        silent_watching += e->response().has_session();
        break;
      }
    }
    silent_watchers.push_back(std::move(w));
  }
}

// --dashboards: each watches a robot's session in turn, from before go to the report.
void Run::open_dashboards() {
  if (options.dashboards <= 0 || robots.empty()) return;
  const auto colon = options.http.rfind(':');
  if (colon == std::string::npos) {
    fmt::print(stderr, "flocke-load: --dashboards needs --http HOST:PORT; none opened\n");
    return;
  }
  const auto port = static_cast<unsigned>(std::stoul(options.http.substr(colon + 1)));
  for (int i = 0; i < options.dashboards; ++i) {
    const std::int64_t session = robots[static_cast<std::size_t>(i) % robots.size()]->stats().session;
    dashboards.push_back(std::make_unique<flocke::load::Dashboard>(port, options.token, session,
                                                                   options.dashboard_poll_s));
    dashboards.back()->start();
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // logged in and watching
}

void Run::give_go() {
  if (started) return;
  started = true;
  setup_deadline.cancel();
  open_silent_watchers();
  open_dashboards();
  setup_done = Clock::now();
  t0 = setup_done + std::chrono::milliseconds(100);
  cpu_at_t0 = sample_process(options.server_pid);
  self_cpu_at_t0 = self_cpu_s();
  machine_at_t0 = machine_busy_s();
  threads_at_t0 = thread_cpu_s(options.server_pid);
  const int n = static_cast<int>(robots.size());
  for (int i = 0; i < n; ++i) {
    const double offset = n > 1 ? options.spread_s * i / n : 0.0;
    robots[i]->go(t0 + seconds_d(offset));
  }
}

void Run::robot_finished(bool streamed) {
  ++finished;
  // The measured window ends with the last robot that streamed (not with robots whose
  // setup failed late).
  if (streamed) {
    sending_done = Clock::now();
    cpu_at_end = sample_process(options.server_pid);
    self_cpu_at_end = self_cpu_s();
    machine_at_end = machine_busy_s();
    threads_at_end = thread_cpu_s(options.server_pid);
  }
}

void Run::robot_closed() {
  if (++closed == static_cast<int>(robots.size())) {
    stopped_sampling = true;
    sampler.cancel();
    setup_deadline.cancel();
  }
}

void Run::sample() {
  if (stopped_sampling) return;
  const ProcSample s = sample_process(options.server_pid);
  if (s.ok) samples.push_back(s);
  sampler.expires_after(std::chrono::seconds(1));
  sampler.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) sample();
  });
}

double percentile(const std::vector<float>& sorted, double q) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(sorted.size())));
  return sorted[std::min(sorted.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string read_token_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read --token-file " + path);
  std::string token;
  std::getline(in, token);
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  return token;
}

// Before the robots: the brain exists (CreateBrain body freenove when it does not).
std::string prepare_brain(const Options& o, const tcp::endpoint& endpoint) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(endpoint);
  std::uint64_t id = 0;
  RecordReader reader;
  auto call = [&](proto::Request request) {
    proto::Envelope envelope;
    envelope.set_request_id(++id);
    *envelope.mutable_request() = std::move(request);
    std::string out;
    append_record(envelope, out);
    asio::write(socket, asio::buffer(out));
    proto::Envelope answer;
    std::array<std::uint8_t, 4096> buffer;
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (!reader.next(answer)) {
      // A server that accepted but never answers (its accept loop stuck, say) is an error
      // after a minute, not a hang.
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      pollfd wait{socket.native_handle(), POLLIN, 0};
      if (left.count() <= 0 || ::poll(&wait, 1, static_cast<int>(left.count())) == 0)
        throw std::runtime_error("the server accepted but did not answer request " +
                                 std::to_string(id) + " of the setup within 60 s");
      const std::size_t n = socket.read_some(asio::buffer(buffer));
      reader.feed({buffer.data(), n});
    }
    return answer;
  };
  proto::Request hello;
  hello.mutable_hello()->set_protocol_version(proto::PROTOCOL_VERSION);
  hello.mutable_hello()->set_token(o.token);
  hello.mutable_hello()->set_client("flocke-load");
  auto answer = call(hello);
  if (answer.has_error())
    throw std::runtime_error("Hello refused: " + answer.error().message());
  proto::Request show;
  show.mutable_show_brain()->set_name(o.brain);
  answer = call(show);
  if (!answer.has_error()) return "existing";
  if (answer.error().code() != proto::NOT_FOUND)
    throw std::runtime_error("ShowBrain " + o.brain + ": " + answer.error().message());
  proto::Request create;
  create.mutable_create_brain()->set_name(o.brain);
  create.mutable_create_brain()->set_body("freenove");
  answer = call(create);
  if (answer.has_error())
    throw std::runtime_error("CreateBrain " + o.brain + ": " + answer.error().message());
  return "created";
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"flocke-load: simulated robots streaming telemetry into a flocke-server"};
  app.add_option("--server", o.server, "HOST:PORT of the server")->capture_default_str();
  app.add_option("--token", o.token, "token of an admin (or a robot granted --brain)");
  app.add_option("--token-file", o.token_file, "file whose first line is the token (admin.token)");
  app.add_option("--robots", o.robots, "simulated robots, one connection each")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  app.add_option("--rate-hz", o.rate_hz, "frames per second per robot")
      ->capture_default_str()->check(CLI::Range(0.1, 10000.0));
  app.add_option("--batch-frames", o.batch_frames, "frames per AppendFrames batch")
      ->capture_default_str()->check(CLI::Range(1, 10000));
  app.add_option("--seconds", o.seconds, "length of each robot's stream")
      ->capture_default_str()->check(CLI::Range(0.1, 86400.0));
  app.add_option("--brain", o.brain, "brain of the sessions (created if missing)")
      ->capture_default_str();
  app.add_option("--window", o.window, "unacknowledged batches per robot before it waits")
      ->capture_default_str()->check(CLI::Range(1, 1000));
  app.add_flag("--json", o.json, "print the result as one JSON object");
  app.add_option("--server-pid", o.server_pid, "sample this process' CPU and RSS from /proc");
  app.add_option("--threads", o.threads, "network threads of the load generator")
      ->capture_default_str()->check(CLI::Range(1, 2));
  app.add_option("--spread", o.spread_s, "robots' first frames are spread over this many seconds")
      ->capture_default_str();
  app.add_option("--grace", o.grace_s,
                 "a robot still sending this long after its schedule ended stops")
      ->capture_default_str();
  app.add_option("--ack-timeout", o.ack_timeout_s, "wait this long for the last acks")
      ->capture_default_str();
  app.add_option("--setup-timeout", o.setup_timeout_s,
                 "start anyway after this long with the robots that connected")
      ->capture_default_str();
  app.add_option("--silent-watchers", o.silent_watchers,
                 "connections that watch the robots' sessions and never read a byte")
      ->check(CLI::Range(0, 100000));
  app.add_option("--dashboards", o.dashboards,
                 "browsers' live dashboards: each logs in, watches a robot's session over the "
                 "WebSocket reading everything, and reads the fleet page's lists as the page does")
      ->check(CLI::Range(0, 1000));
  app.add_option("--dashboard-poll", o.dashboard_poll_s,
                 "seconds between a dashboard's reads of the fleet page's lists (the page: 10; "
                 "also after a fleet event, at most once a second)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--http", o.http, "HOST:PORT of the server's HTTP port (for --dashboards)");
  app.add_flag("--check", o.check,
               "exit 1 unless every robot connected and ended its session, nothing was lost, "
               "doubled or refused, and there were no errors (never checks timing)");
  CLI11_PARSE(app, argc, argv);

  try {
    if (o.token.empty() && !o.token_file.empty()) o.token = read_token_file(o.token_file);
    if (o.token.empty()) throw std::runtime_error("no token: pass --token or --token-file");
    const auto colon = o.server.rfind(':');
    if (colon == std::string::npos) throw std::runtime_error("--server is HOST:PORT");
    Run run(o);
    {
      tcp::resolver resolver(run.io);
      run.endpoint = *resolver.resolve(o.server.substr(0, colon), o.server.substr(colon + 1)).begin();
    }
    const std::string brain_note = prepare_brain(o, run.endpoint);

    const auto total_s = static_cast<std::size_t>(o.spread_s + o.seconds + o.grace_s + 120);
    run.acked_per_second = std::vector<std::atomic<std::uint64_t>>(total_s);
    for (int i = 0; i < o.robots; ++i) run.robots.push_back(std::make_shared<Robot>(run, i));
    asio::post(run.coordinator, [&run] {
      run.sample();
      run.setup_deadline.expires_after(seconds_d(run.options.setup_timeout_s));
      run.setup_deadline.async_wait([&run](const boost::system::error_code& ec) {
        if (!ec) run.give_go();
      });
    });
    for (auto& r : run.robots) r->start();
    std::vector<std::thread> threads;
    for (int i = 1; i < o.threads; ++i) threads.emplace_back([&run] { run.io.run(); });
    run.io.run();
    for (auto& t : threads) t.join();
    const auto program_end = Clock::now();
    flocke::load::Dashboard::Stats dash;
    int dash_watching = 0;
    for (auto& d : run.dashboards) {
      d->stop();
      dash.messages += d->stats().messages;
      dash.bytes += d->stats().bytes;
      dash.frames += d->stats().frames;
      dash.polls += d->stats().polls;
      dash_watching += d->stats().watching;
      if (dash.error.empty()) dash.error = d->stats().error;
    }

    // ---- totals ----
    RobotStats sum;
    std::vector<float> latencies;
    int connected = 0, ended = 0, shown = 0, late_robots = 0;
    double worst_end_late = 0, worst_late = 0;
    std::uint64_t stored = 0, doubled = 0;
    Clock::time_point last_ack = run.t0;
    const double batch_period_s = o.batch_frames / o.rate_hz;
    for (const auto& r : run.robots) {
      const RobotStats& s = r->stats();
      connected += s.connected;
      ended += s.ended;
      shown += s.shown;
      sum.frames_planned += s.frames_planned;
      sum.frames_sent += s.frames_sent;
      sum.frames_acked += s.frames_acked;
      sum.frames_acked_again += s.frames_acked_again;
      sum.frames_refused += s.frames_refused;
      sum.frames_unanswered += s.frames_unanswered;
      sum.frames_unsent += s.frames_unsent;
      sum.batches_sent += s.batches_sent;
      sum.events += s.events;
      if (s.frames_stored >= 0) {
        stored += static_cast<std::uint64_t>(s.frames_stored);
        if (static_cast<std::uint64_t>(s.frames_stored) > s.frames_sent)
          doubled += static_cast<std::uint64_t>(s.frames_stored) - s.frames_sent;
      }
      if (s.end_late_s > batch_period_s) ++late_robots;
      worst_end_late = std::max(worst_end_late, s.end_late_s);
      worst_late = std::max(worst_late, s.max_late_s);
      if (s.last_ack > last_ack) last_ack = s.last_ack;
      latencies.insert(latencies.end(), s.latency_ms.begin(), s.latency_ms.end());
      for (const auto& [kind, n] : s.errors) sum.errors[kind] += n;
      for (const auto& [kind, m] : s.error_examples) sum.error_examples.emplace(kind, m);
      sum.reconnects += s.reconnects;
    }
    doubled += sum.frames_acked_again;
    // Frames of robots whose ShowSession failed are unknown, not lost; lost counts only
    // robots the server told us about.
    std::uint64_t sent_shown = 0, acked_shown = 0;
    for (const auto& r : run.robots) {
      if (r->stats().frames_stored < 0) continue;
      sent_shown += r->stats().frames_sent;
      acked_shown += r->stats().frames_acked;
    }
    const std::uint64_t lost = sent_shown > stored ? sent_shown - stored : 0;
    const std::uint64_t lost_acked = acked_shown > stored ? acked_shown - stored : 0;
    std::sort(latencies.begin(), latencies.end());
    const double run_s = run.started ? std::max(1e-9, seconds_between(run.t0, last_ack)) : 0;
    // The robots start over the spread and stop over it as well: frames over the run less
    // one spread is the rate at full load (the offered rate when the server keeps up).
    const double full_s = std::max(1e-9, run_s - o.spread_s);
    const double achieved = run_s > 0 ? static_cast<double>(sum.frames_acked) / full_s : 0;
    // Per-second ingest over the steady part: after the spread, before the schedule ends.
    std::vector<std::uint64_t> steady;
    for (std::size_t s = static_cast<std::size_t>(std::ceil(o.spread_s)) + 1;
         s + 1 < static_cast<std::size_t>(o.spread_s + o.seconds) && s < run.acked_per_second.size();
         ++s)
      steady.push_back(run.acked_per_second[s].load());
    std::sort(steady.begin(), steady.end());
    std::uint64_t errors_total = 0;
    for (const auto& [kind, n] : sum.errors) errors_total += n;

    double cpu_pct = -1, rss_peak = -1, rss_start = -1, rss_end = -1, cpu_peak_1s = -1;
    double measured_s = run.started && run.sending_done > run.t0
                            ? seconds_between(run.t0, run.sending_done) : 0;
    if (run.cpu_at_t0.ok && run.cpu_at_end.ok && measured_s > 0) {
      cpu_pct = 100.0 * (run.cpu_at_end.cpu_s - run.cpu_at_t0.cpu_s) / measured_s;
    }
    if (!run.samples.empty()) {
      rss_start = run.cpu_at_t0.ok ? run.cpu_at_t0.rss_mb : run.samples.front().rss_mb;
      rss_end = run.cpu_at_end.ok ? run.cpu_at_end.rss_mb : run.samples.back().rss_mb;
      rss_peak = std::max(rss_start, rss_end);
      for (std::size_t i = 0; i < run.samples.size(); ++i) {
        rss_peak = std::max(rss_peak, run.samples[i].rss_mb);
        if (i > 0)
          cpu_peak_1s = std::max(cpu_peak_1s, 100.0 * (run.samples[i].cpu_s - run.samples[i - 1].cpu_s));
      }
    }
    const double self_cpu_pct =
        measured_s > 0 ? 100.0 * (run.self_cpu_at_end - run.self_cpu_at_t0) / measured_s : -1;
    // The server's threads, busiest first (% of one core over the measured window).
    std::vector<double> thread_pcts;
    if (measured_s > 0) {
      for (const auto& [tid, end_s] : run.threads_at_end) {
        const auto start = run.threads_at_t0.find(tid);
        thread_pcts.push_back(100.0 * (end_s - (start == run.threads_at_t0.end() ? 0 : start->second)) /
                              measured_s);
      }
      std::sort(thread_pcts.rbegin(), thread_pcts.rend());
    }
    const double machine_pct =
        measured_s > 0 ? 100.0 * (run.machine_at_end - run.machine_at_t0) / measured_s : -1;
    const double others_pct =
        machine_pct - self_cpu_pct - (cpu_pct >= 0 ? cpu_pct : 0);
    const double setup_s = run.started ? seconds_between(run.program_start, run.setup_done) : 0;

    const bool correct = connected == o.robots && ended == o.robots && shown == o.robots &&
                         lost == 0 && doubled == 0 && lost_acked == 0 &&
                         sum.frames_refused == 0 && sum.frames_unanswered == 0 &&
                         sum.frames_unsent == 0 && errors_total == 0;

    if (o.json) {
      nlohmann::json j;
      j["options"] = {{"server", o.server},         {"robots", o.robots},
                      {"rate_hz", o.rate_hz},       {"batch_frames", o.batch_frames},
                      {"seconds", o.seconds},       {"brain", o.brain},
                      {"brain_was", brain_note},    {"window", o.window},
                      {"threads", o.threads},       {"spread_s", o.spread_s},
                      {"silent_watchers", o.silent_watchers}};
      j["silent_watching"] = run.silent_watching;
      j["dashboards"] = {{"opened", o.dashboards},       {"watching", dash_watching},
                         {"messages", dash.messages},    {"bytes", dash.bytes},
                         {"frames", dash.frames},        {"fleet_polls", dash.polls},
                         {"first_error", dash.error}};
      j["robots_connected"] = connected;
      j["sessions_ended"] = ended;
      j["setup_s"] = setup_s;
      j["frames"] = {{"planned", sum.frames_planned},   {"sent", sum.frames_sent},
                     {"acked", sum.frames_acked},       {"stored", stored},
                     {"lost", lost},                    {"lost_after_ack", lost_acked},
                     {"doubled", doubled},              {"refused", sum.frames_refused},
                     {"unanswered", sum.frames_unanswered}, {"unsent", sum.frames_unsent}};
      j["batches_sent"] = sum.batches_sent;
      j["frame_bytes"] = run.frame_bytes;
      j["batch_envelope_bytes"] = run.batch_bytes;
      j["ack_latency_ms"] = {{"count", latencies.size()},     {"p50", percentile(latencies, 0.50)},
                             {"p90", percentile(latencies, 0.90)}, {"p99", percentile(latencies, 0.99)},
                             {"max", latencies.empty() ? 0.0 : latencies.back()}};
      j["rate"] = {{"offered_frames_s", o.robots * o.rate_hz},
                   {"achieved_frames_s", achieved},
                   {"run_s", run_s},
                   {"steady_frames_s_min", steady.empty() ? 0 : steady.front()},
                   {"steady_frames_s_median", steady.empty() ? 0 : steady[steady.size() / 2]},
                   {"steady_frames_s_max", steady.empty() ? 0 : steady.back()}};
      j["lateness"] = {{"robots_late_at_end", late_robots},
                       {"worst_end_late_ms", worst_end_late * 1000},
                       {"worst_late_ms", worst_late * 1000}};
      if (o.server_pid > 0)
        j["server"] = {{"pid", o.server_pid},       {"cpu_pct", cpu_pct},
                       {"cpu_pct_peak_1s", cpu_peak_1s}, {"rss_start_mb", rss_start},
                       {"rss_end_mb", rss_end},     {"rss_peak_mb", rss_peak},
                       {"measured_s", measured_s},
                       {"thread_cpu_pct", thread_pcts}};
      j["load_generator_cpu_pct"] = self_cpu_pct;
      j["machine_cpu_pct"] = machine_pct;  // all processes, 200 = both cores
      j["others_cpu_pct"] = others_pct;    // neither the server nor flocke-load
      j["events"] = sum.events;
      j["errors"] = sum.errors;
      j["error_examples"] = sum.error_examples;
      j["reconnects"] = sum.reconnects;
      j["errors_total"] = errors_total;
      j["correct"] = correct;
      j["wall_s"] = seconds_between(run.program_start, program_end);
      fmt::print("{}\n", j.dump());
    } else {
      fmt::print("flocke-load: {} robots at {} Hz, {} frames a batch, window {}, {} s, against {} "
                 "({} thread{}; brain '{}' {})\n",
                 o.robots, o.rate_hz, o.batch_frames, o.window, o.seconds, o.server, o.threads,
                 o.threads == 1 ? "" : "s", o.brain, brain_note);
      fmt::print("setup:    {}/{} robots connected and in a session after {:.2f} s; {} ended, {} shown\n",
                 connected, o.robots, setup_s, ended, shown);
      if (o.dashboards > 0)
        fmt::print("dashboards: {}/{} watching; {} messages, {} bytes, {} frames; {} fleet polls{}\n",
                   dash_watching, o.dashboards, dash.messages, dash.bytes, dash.frames, dash.polls,
                   dash.error.empty() ? "" : "; first error: " + dash.error);
      if (o.silent_watchers > 0)
        fmt::print("watchers: {}/{} silent watchers watching the sessions, never reading\n",
                   run.silent_watching, o.silent_watchers);
      fmt::print("frames:   planned {}, sent {}, acked {}, stored by the server {}{}\n",
                 sum.frames_planned, sum.frames_sent, sum.frames_acked, stored,
                 shown < connected
                     ? fmt::format(" (unknown for {} robots that could not read their session; "
                                   "lost counts only the others)",
                                   connected - shown)
                     : std::string());
      fmt::print("          lost {} (of them acked {}), doubled {}, refused {}, unanswered {}, "
                 "unsent {}\n",
                 lost, lost_acked, doubled, sum.frames_refused, sum.frames_unanswered,
                 sum.frames_unsent);
      fmt::print("          a frame is {} bytes serialised, a batch envelope {} bytes\n",
                 run.frame_bytes, run.batch_bytes);
      fmt::print("ack:      {} batches, latency ms p50 {:.2f}  p90 {:.2f}  p99 {:.2f}  max {:.2f}\n",
                 latencies.size(), percentile(latencies, 0.5), percentile(latencies, 0.9),
                 percentile(latencies, 0.99), latencies.empty() ? 0.0 : latencies.back());
      fmt::print("rate:     offered {:.0f} frames/s, achieved {:.0f} frames/s acked (over {:.1f} s less the "
                 "start spread); {}\n",
                 o.robots * o.rate_hz, achieved, run_s,
                 steady.empty() ? std::string("too short a run for steady seconds")
                                : fmt::format("steady seconds min {} median {} max {}", steady.front(),
                                              steady[steady.size() / 2], steady.back()));
      fmt::print("schedule: {} robots ended more than one batch late; worst lateness at the end "
                 "{:.1f} ms, at any batch {:.1f} ms\n",
                 late_robots, worst_end_late * 1000, worst_late * 1000);
      if (o.server_pid > 0)
        fmt::print("server:   pid {}: CPU {:.1f} % of one core over {:.1f} s (peak second {:.0f} %), "
                   "RSS start {:.1f} MB, end {:.1f} MB, peak {:.1f} MB\n",
                   o.server_pid, cpu_pct, measured_s, cpu_peak_1s, rss_start, rss_end, rss_peak);
      if (!thread_pcts.empty()) {
        std::string list;
        for (std::size_t i = 0; i < thread_pcts.size() && i < 8; ++i)
          list += fmt::format("{}{:.0f}", i ? " " : "", thread_pcts[i]);
        fmt::print("          its {} threads, busiest first, % of one core: {}\n", thread_pcts.size(), list);
      }
      fmt::print("client:   flocke-load itself used {:.1f} % of one core; the machine {:.0f} % "
                 "({} cores), other processes {:.0f} %\n",
                 self_cpu_pct, machine_pct, std::thread::hardware_concurrency(), others_pct);
      if (sum.errors.empty()) {
        fmt::print("errors:   none\n");
      } else {
        fmt::print("errors:   {}\n", errors_total);
        for (const auto& [kind, n] : sum.errors) {
          const auto example = sum.error_examples.find(kind);
          fmt::print("          {:>8}  {}{}\n", n, kind,
                     example == sum.error_examples.end() ? "" : " (" + example->second + ")");
        }
        if (sum.reconnects > 0)
          fmt::print("          {} robots lost their link and tried to reconnect to end their "
                     "sessions\n", sum.reconnects);
      }
    }
    if (o.check && !correct) {
      fmt::print(stderr, "flocke-load: check failed: frames lost, doubled, refused or unanswered, "
                         "or a robot did not finish its session (see above)\n");
      return 1;
    }
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "flocke-load: {}\n", e.what());
    return 2;
  }
}
