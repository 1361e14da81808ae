// The A/B(/C) persistence experiment.
#include "client/robot/ab_experiment.h"

#include <fmt/core.h>

#include <unistd.h>
#include <chrono>

#include <cmath>

#include "client/lib/registry.h"
#include "core/brain_state.h"

namespace flocke::robot {
namespace {

void say(const AbOptions& o, const std::string& line) {
  if (o.log) o.log(line);
}

// The brain, created for --prepare if it does not exist; returns its body.
std::string ensure_brain(client::Registry& registry, const AbOptions& o) {
  try {
    return registry.brain(o.brain).body();
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kNotFound || !o.prepare) throw;
  }
  registry.create_brain(client::NewBrain(o.brain, o.body));
  say(o, fmt::format("created brain '{}' ({} body)", o.brain, o.body));
  return o.body;
}

RobotSessionOptions session_options(const AbOptions& o, const std::string& body) {
  RobotSessionOptions s;
  s.connect = o.connect;
  s.brain = o.brain;
  s.brain_spec.body = body;
  s.loop = o.loop;
  s.autosave_every = std::chrono::seconds(0);
  s.spool_dir = o.spool_dir;
  return s;
}

struct Stat {
  double mean = 0.0, sd = 0.0;
  std::size_t count = 0;  // runs that had the figure
};
Stat stat_of(const std::vector<nlohmann::ordered_json>& runs, const std::string& key) {
  Stat s;
  std::vector<double> values;
  for (const auto& r : runs)
    if (r.value("end", "") == "completed" && r.contains(key) && r[key].is_number()) {
      const double v = r[key].get<double>();
      if (key == "steps_to_competence" && v < 0) continue;  // never reached: not a count
      values.push_back(v);
    }
  s.count = values.size();
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= static_cast<double>(values.size());
  if (values.size() > 1) {
    double sum = 0.0;
    for (double v : values) sum += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(sum / static_cast<double>(values.size() - 1));
  }
  return s;
}

std::size_t completed_runs(const AbArm& arm) {
  std::size_t n = 0;
  for (const auto& s : arm.summaries) n += s.value("end", "") == "completed";
  return n;
}

}  // namespace

void give_gate_and_cpg_phase(const Brain& trained, Brain& fresh) {
  fresh.gate().mutable_state() = trained.gate().state();
  // The running CPG's phase only: its maturation and (Mogli) learnt coupling are
  // experience, which C must not get.
  switch (trained.config().cpg) {
    case CpgKind::kSine:
      fresh.spinal_cpg().mutable_state().phase_rad = trained.spinal_cpg().state().phase_rad;
      break;
    case CpgKind::kFreenove:
      fresh.freenove_cpg().mutable_state().phase_rad = trained.freenove_cpg().state().phase_rad;
      break;
    case CpgKind::kMogli:
      fresh.mogli_cpg().mutable_state().phase_rad = trained.mogli_cpg().state().phase_rad;
      break;
  }
}

AbResult run_ab_experiment(const AbOptions& o, const BackendFactory& backend, StopFlag& stop) {
  if (o.seeds < 1 || o.seeds > 100)
    throw Error(ErrorKind::kInvalidArgument, "--seeds must be 1-100");
  AbResult result;
  // Unique per run (two runs in one second, or on two machines, never share branches).
  result.run = fmt::format("{}-{}",
                           std::chrono::duration_cast<std::chrono::milliseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count(),
                           ::getpid());
  auto registry = client::Registry::connect(o.connect);
  const std::string body = ensure_brain(registry, o);

  if (o.prepare) {
    for (int i = 0; i < o.prepare_sessions && stop.load() == 0; ++i) {
      RobotSessionOptions s = session_options(o, body);
      s.loop.steps = o.prepare_steps;
      auto b = backend(body, s.loop.steps, o.first_seed + 1000 + static_cast<std::uint64_t>(i));
      const auto r = run_robot_session(*b, s, stop);
      result.prepare_sessions.push_back(r.session_id);
      say(o, fmt::format("prepare: session {} trained the head to {} steps over {} sessions",
                         r.session_id, r.after.total_steps, r.after.session_count));
    }
  }

  // B's start, for every seed: the head now.
  const proto::Pulled head = registry.pull(o.brain);
  result.head_version = head.version().id();
  RobotSessionOptions base = session_options(o, body);
  const Brain trained = client::make_session_brain(base.brain_spec, &head.state());
  // A and C are fresh brains of B's kind: its topology and its CPG.
  base.brain_spec.preset = trained.config().preset;
  base.brain_spec.cpg = trained.config().cpg;
  if (trained.counters().total_steps == 0) {
    say(o, fmt::format("brain '{}' has no training yet: B is a fresh brain too (run with "
                       "--prepare to train it first)",
                       o.brain));
  }

  for (int i = 0; i < o.seeds && stop.load() == 0; ++i) {
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(i);
    for (const char arm : {'A', 'B', 'C'}) {
      if (stop.load() != 0) break;
      RobotSessionOptions s = base;
      s.push_branch = fmt::format("ab/{}/{}{}", result.run, static_cast<char>(arm + 32), i + 1);
      s.brain_spec.fresh_seed = seed;
      if (arm == 'A') s.fresh = true;
      if (arm == 'B') s.start_spec = result.head_version;
      if (arm == 'C') {
        client::SessionBrainSpec spec = base.brain_spec;
        spec.fresh_seed = seed;
        Brain start = client::make_session_brain(spec, nullptr);
        give_gate_and_cpg_phase(trained, start);
        const proto::BrainState start_state = save_brain_state(start);
        client::Push push(o.brain, start_state, "");
        push.branch = s.push_branch;
        push.message = fmt::format("fresh brain (seed {}) with the gate and CPG phase of {}", seed,
                                   result.head_version.substr(0, 12));
        s.start_spec = registry.push(push).version().id();
      }
      auto b = backend(body, s.loop.steps, seed);
      RobotSessionResult r;
      try {
        r = run_robot_session(*b, s, stop);
      } catch (const Error& e) {
        // The runs so far stand; the table shows them and says why it stopped.
        result.error = fmt::format("seed {}, arm {}: {}", seed, arm, e.what());
        return result;
      }
      auto& out = result.arms[arm];
      out.summaries.push_back(r.summary);
      out.sessions.push_back(r.session_id);
      out.versions.push_back(r.end_version);
      say(o, fmt::format("seed {}: arm {} session {}: competence {:.3f} -> {:.3f}, {:.2f} m", seed,
                         arm, r.session_id, r.figures.initial_competence,
                         r.figures.final_competence, r.figures.distance_m));
    }
  }
  return result;
}

const std::vector<std::pair<std::string, std::string>>& ab_rows() {
  static const std::vector<std::pair<std::string, std::string>> rows = {
      {"initial_competence", "initial competence"},
      {"initial_cpg_weight", "initial CPG weight"},
      {"steps_to_competence", "steps to competence >= 0.99"},
      {"peak_firing_rate", "peak firing rate"},
      {"mean_da", "mean DA"},
      {"seconds", "duration (s)"},
      {"steps", "steps"},
      {"prior_steps", "prior experience (steps)"},
      {"prior_sessions", "prior experience (sessions)"},
      {"after_steps", "accumulated after (steps)"},
      {"after_sessions", "accumulated after (sessions)"},
      {"distance_first_2000_m", "distance, first 2,000 steps (m)"},
      {"falls_first_2000", "falls, first 2,000 steps"},
      {"distance_m", "distance, whole session (m)"},
      {"falls", "falls, whole session"},
      {"actor_share", "actor share of the command"},
  };
  return rows;
}

nlohmann::ordered_json ab_json(const AbResult& result) {
  nlohmann::ordered_json out;
  for (const auto& [arm, runs] : result.arms) {
    nlohmann::ordered_json a, sd;
    for (const auto& [key, label] : ab_rows()) {
      const Stat s = stat_of(runs.summaries, key);
      a[key] = s.count > 0 ? nlohmann::ordered_json(s.mean) : nlohmann::ordered_json();
      sd[key] = s.sd;
    }
    a["sd"] = sd;
    a["runs"] = runs.summaries.size();
    a["completed_runs"] = completed_runs(runs);
    a["reached_competence"] = stat_of(runs.summaries, "steps_to_competence").count;
    a["sessions"] = runs.sessions;
    a["versions"] = runs.versions;
    out[std::string(1, arm)] = a;
  }
  return out;
}

std::string ab_table(const AbResult& result) {
  std::string out = fmt::format("{:<34}", "");
  const char* names[] = {"A: fresh", "B: loaded", "C: fresh + B's gate"};
  for (int i = 0; i < 3; ++i) out += fmt::format("{:>22}", names[i]);
  out += "\n";
  for (const auto& [key, label] : ab_rows()) {
    out += fmt::format("{:<34}", label);
    for (const char arm : {'A', 'B', 'C'}) {
      const auto it = result.arms.find(arm);
      if (it == result.arms.end() || it->second.summaries.empty()) {
        out += fmt::format("{:>22}", "-");
        continue;
      }
      const Stat s = stat_of(it->second.summaries, key);
      const bool integral = key == "steps" || key.find("prior") == 0 || key.find("after") == 0 ||
                            key.find("falls") == 0 || key == "steps_to_competence";
      const std::size_t completed = completed_runs(it->second);
      if (s.count == 0) {
        out += fmt::format("{:>22}", completed == 0 ? "-" : "never");
        continue;
      }
      std::string cell = integral ? fmt::format("{:.0f}", s.mean) : fmt::format("{:.3f}", s.mean);
      if (s.count > 1)
        cell += integral ? fmt::format(" ± {:.0f}", s.sd) : fmt::format(" ± {:.3f}", s.sd);
      if (s.count < completed) cell += fmt::format(" ({}/{})", s.count, completed);
      out += fmt::format("{:>22}", cell);
    }
    out += "\n";
  }
  for (const auto& [arm, runs] : result.arms) {
    const std::size_t completed = completed_runs(runs);
    if (completed < runs.summaries.size()) {
      out += fmt::format("arm {}: {} of {} runs completed; the others (stopped) are not averaged\n",
                         arm, completed, runs.summaries.size());
    }
  }
  return out;
}

}  // namespace flocke::robot
