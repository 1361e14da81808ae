// flocke-dedup-bench: what real learning sessions cost the store. A brain is trained
// session after session on the synthetic body (3,000 steps each, as a short robot run),
// each session's brain pushed on the last; prints the bytes one fresh version takes, the
// bytes each further version adds (chunk payload), and the store file after a checkpoint.
// --files DIR also writes every session's brain file, for the git and zstd comparisons of
// tests/bench/dedup_anchors.sh.
#include <fmt/core.h>
#include <CLI/CLI.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"
#include "storage/brain_registry.h"

namespace {

struct Figures {
  std::int64_t first_version_bytes = 0;
  std::int64_t payload_bytes = 0;
  std::int64_t file_bytes = 0;
  int versions = 0;
};

Figures run_sessions(const std::string& preset, std::uint64_t seed, int sessions, long steps,
                     const std::filesystem::path& dir, const std::filesystem::path& files) {
  namespace storage = flocke::storage;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto store = dir / "registry.db";
  Figures figures;
  {
    storage::BrainRegistry registry(store);
    flocke::BrainConfig config;
    config.preset = preset;
    config.seed = seed;
    flocke::Brain brain(config);
    flocke::proto::BrainState state = flocke::save_brain_state(brain);
    registry.create_brain("rex", "robot", preset, state.topology_fingerprint());
    const storage::Author robot{storage::AuthorKind::kRobot, "dog-1"};
    storage::PushOptions push;
    push.author = robot;
    push.message = "fresh";
    std::string head = registry.push("rex", state, push).version.id;
    figures.first_version_bytes = registry.size().chunk_payload_bytes;
    flocke::MotorCommand command;
    for (int session = 1; session <= sessions; ++session) {
      flocke::SyntheticBody body(seed * 1000 + static_cast<std::uint64_t>(session));
      brain.begin_session();
      for (long i = 0; i < steps; ++i) {
        brain.step(body.sensors(), command);
        body.apply(command);
      }
      brain.end_session();
      state = flocke::save_brain_state(brain);
      if (!files.empty()) {
        std::ofstream out(files / fmt::format("{}-session-{:03}.pb", preset, session),
                          std::ios::binary);
        state.SerializeToOstream(&out);
      }
      push.parent = head;
      push.message = "session";
      head = registry.push("rex", state, push).version.id;
    }
    const auto size = registry.size();
    figures.payload_bytes = size.chunk_payload_bytes;
    figures.versions = static_cast<int>(size.versions);
  }  // closing the last connection checkpoints the WAL into the file
  figures.file_bytes = static_cast<std::int64_t>(std::filesystem::file_size(store));
  return figures;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"flocke-dedup-bench: store bytes per version for real learning sessions"};
  std::vector<std::string> presets{"freenove-560", "go2"};
  std::vector<std::uint64_t> seeds{1, 2, 3};
  int sessions = 100;
  long steps = 3000;
  std::string files, keep;
  app.add_option("--preset", presets, "topology presets")->capture_default_str();
  app.add_option("--seed", seeds, "seeds (each a separate brain and store)")->capture_default_str();
  app.add_option("--sessions", sessions, "sessions per brain")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--steps", steps, "control steps per session")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--files", files,
                 "also write each session's brain file into this folder (first seed only)");
  app.add_option("--keep", keep, "keep the last store here (registry.db), to look inside");
  CLI11_PARSE(app, argc, argv);
  if (!files.empty()) std::filesystem::create_directories(files);

  fmt::print("{:<13} {:>4} {:>9} {:>14} {:>16} {:>14} {:>14}\n", "preset", "seed", "versions",
             "fresh bytes", "bytes/session", "payload MB", "file MB");
  for (const std::string& preset : presets) {
    for (std::uint64_t seed : seeds) {
      const auto dir =
          std::filesystem::temp_directory_path() / fmt::format("flocke-dedup-bench-{}", ::getpid());
      const bool write_files = !files.empty() && seed == seeds.front();
      const Figures f = run_sessions(preset, seed, sessions, steps, dir, write_files ? files : "");
      const double per_session = static_cast<double>(f.payload_bytes - f.first_version_bytes) /
                                 static_cast<double>(sessions);
      fmt::print("{:<13} {:>4} {:>9} {:>14} {:>16.0f} {:>14.3f} {:>14.3f}\n", preset, seed,
                 f.versions, f.first_version_bytes, per_session, f.payload_bytes / 1e6,
                 f.file_bytes / 1e6);
      if (!keep.empty()) {
        std::filesystem::create_directories(keep);
        std::filesystem::copy_file(dir / "registry.db", std::filesystem::path(keep) / "registry.db",
                                   std::filesystem::copy_options::overwrite_existing);
      }
      std::filesystem::remove_all(dir);
    }
  }
  return 0;
}
