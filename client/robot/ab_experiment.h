// The persistence experiment (the paper's Table 5) through real sessions on a server, with
// the session code flocke-robot runs:
//   A: a fresh brain;
//   B: the head that earlier sessions trained;
//   C: a fresh brain given only B's gate state and CPG phase, so the table
//      shows what B's learnt weights add beyond the gate's counters.
// No arm moves head: each pushes to its own branch ab/<run>/<arm><i>. C's start brain is
// pushed first as a version of that branch, so every arm's session replays from a version.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "client/robot/robot_session.h"

namespace flocke::robot {

// A backend for one session: the brain's body, the session's steps and a seed.
using BackendFactory = std::function<std::unique_ptr<RobotBackend>(const std::string& body,
                                                                   long steps, std::uint64_t seed)>;

struct AbOptions {
  client::ConnectOptions connect;
  std::string brain;
  std::string body = "freenove";  // for --prepare's new brain; an existing brain keeps its own
  LoopOptions loop;               // per arm
  int seeds = 1;
  std::uint64_t first_seed = 1;  // arm i's fresh brains (A, C) get first_seed + i
  bool prepare = false;          // train the head first with prepare_sessions sessions
  int prepare_sessions = 2;
  long prepare_steps = 5000;
  std::filesystem::path spool_dir = "flocke-spool";
  std::function<void(const std::string&)> log;
};

struct AbArm {
  std::vector<nlohmann::ordered_json> summaries;  // one per seed, as stored with the session
  std::vector<std::int64_t> sessions;
  std::vector<std::string> versions;  // each run's pushed version
};

struct AbResult {
  std::string run;           // the branches' prefix, ab/<run>/
  std::string head_version;  // B's start
  std::vector<std::int64_t> prepare_sessions;
  std::map<char, AbArm> arms;  // 'A', 'B', 'C'
  std::string error;           // why the experiment ended early ("" = it did not)
};

// The C arm's start: `fresh` given the gate's state and the running CPG's phase of
// `trained` (not the CPG's maturation or learnt coupling: those are experience).
void give_gate_and_cpg_phase(const Brain& trained, Brain& fresh);

// Error(kUnavailable) when the server cannot be reached at the start; a failed session
// later ends the experiment with the runs so far and AbResult::error; a stop (SIGINT) ends
// the current session cleanly and the experiment there.
AbResult run_ab_experiment(const AbOptions& options, const BackendFactory& backend, StopFlag& stop);

// The keys of the table, in order: {json key, row label}.
const std::vector<std::pair<std::string, std::string>>& ab_rows();
// {"A": {key: mean, ..., "sd": {key: sd}, "sessions": [...]}, "B": ..., "C": ...}
nlohmann::ordered_json ab_json(const AbResult& result);
// The table for people: one row per figure, a column per arm, mean ± sd with seeds > 1.
// Only completed runs count (a stopped one is listed in the sessions, not averaged);
// steps to competence counts the runs that reached it, "(n/N)" when not all did.
std::string ab_table(const AbResult& result);

}  // namespace flocke::robot
