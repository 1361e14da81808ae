// libFuzzer target for the session log's appends (storage/session_log.h): a robot resends
// frames in whatever batches it likes, and what is stored must be each frame once, a
// conflict exactly when a frame differs from the stored one of its sequence (with nothing
// of that batch stored), and every acknowledged frame must read back as it was sent.
// Input: 3 bytes an append: the first sequence (0-255), the frame count (1-32) and a byte
// whose bits say which frames of the batch carry the other of two contents of their
// sequence. Each input is one new session on a store that lives for the run; a model of
// what must be stored is checked against every append's result, and against the session's
// frame count and its frames read back at the end.
#include <stdlib.h>  // mkdtemp

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "proto/error.h"
#include "storage/brain_registry.h"
#include "storage/session_log.h"

namespace {

namespace storage = flocke::storage;

storage::BrainRegistry* registry = nullptr;  // leaked on purpose, as in the other targets
std::filesystem::path data_dir;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz_frame_appends: %s\n", what.c_str());
  std::abort();
}

// One of the two contents a sequence can have (`other`), so a resend is byte-identical and
// a change is a real difference in one field.
flocke::proto::Frame frame(std::uint64_t sequence, bool other) {
  flocke::proto::Frame f;
  f.set_sequence(sequence);
  f.set_time_s(0.02 * static_cast<double>(sequence));
  for (int j = 0; j < 3; ++j) f.add_joint_angle_rad(0.001f * static_cast<float>(sequence + j));
  f.set_competence(other ? 0.75f : 0.25f);
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Every append commits with an fsync: on tmpfs that costs little, on a disk it would be
  // most of the run.
  const std::filesystem::path base =
      std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
  std::string dir = (base / "flocke-fuzz-XXXXXX").string();
  if (mkdtemp(dir.data()) == nullptr) fail("cannot make a temporary folder in " + dir);
  data_dir = dir;
  std::atexit([] { std::filesystem::remove_all(data_dir); });
  registry = new storage::BrainRegistry(data_dir / "registry.db");
  registry->create_brain("rex", "freenove", "freenove-560", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  storage::SessionLog& log = registry->sessions();
  const std::int64_t session = log.start("rex", "dog-1", storage::SessionKind::kSim, "");
  std::map<std::uint64_t, bool> stored;  // sequence -> which content is stored
  for (std::size_t at = 0; at + 3 <= size && at < 3 * 64; at += 3) {
    const std::uint64_t first = data[at];
    const int count = 1 + data[at + 1] % 32;
    const std::uint8_t which = data[at + 2];
    flocke::proto::FrameBatch batch;
    batch.set_first_sequence(first);
    bool differs = false, adds = false;
    std::uint64_t first_difference = 0;
    for (int i = 0; i < count; ++i) {
      const std::uint64_t s = first + static_cast<std::uint64_t>(i);
      const bool other = (which >> (i % 8)) & 1;
      *batch.add_frames() = frame(s, other);
      const auto it = stored.find(s);
      if (it == stored.end()) {
        adds = true;
      } else if (it->second != other && !differs) {
        differs = true;
        first_difference = s;
      }
    }
    bool result = false;
    try {
      result = log.append(session, batch);
    } catch (const flocke::Error& e) {
      if (!differs || e.kind() != flocke::ErrorKind::kConflict)
        fail(std::string("append refused: ") + e.what());
      if (std::string(e.what()).find("frame " + std::to_string(first_difference) + " differs") ==
          std::string::npos)
        fail(std::string("the conflict does not name frame ") + std::to_string(first_difference) +
             ": " + e.what());
      continue;
    }
    if (differs) fail("a batch with a changed frame was stored");
    if (result != adds) fail(adds ? "new frames were called a resend" : "a resend was stored");
    for (int i = 0; i < count; ++i)
      stored.emplace(first + static_cast<std::uint64_t>(i), (which >> (i % 8)) & 1);
  }
  if (log.info(session).frame_count != static_cast<std::int64_t>(stored.size()))
    fail("frame_count " + std::to_string(log.info(session).frame_count) + ", stored " +
         std::to_string(stored.size()));
  // Every frame, once, in order, as sent.
  const auto frames = log.frames(session);
  if (frames.size() != stored.size()) fail("read back a different number of frames");
  auto it = stored.begin();
  for (const auto& f : frames) {
    if (f.sequence() != it->first ||
        f.SerializeAsString() != frame(it->first, it->second).SerializeAsString())
      fail("frame " + std::to_string(it->first) + " reads back other than it was sent");
    ++it;
  }
  log.end(session, storage::SessionStatus::kEnded, "", "{}");
  return 0;
}
