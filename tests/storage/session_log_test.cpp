// Sessions and frame batches: lifecycle, idempotent appends, range reads, CSV export.
#include "storage/session_log.h"

#include <functional>
#include <limits>

#include <sstream>

#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

class Sessions : public testing::StoreWithBrain {
 protected:
  void SetUp() override {
    StoreWithBrain::SetUp();
    start_ = first_;
    batches_ = testing::telemetry(500, 50);
  }
  SessionLog& log() { return reg_->sessions(); }

  std::string start_;
  std::vector<proto::FrameBatch> batches_;
};

TEST_F(Sessions, ASessionRecordsItsRobotBrainVersionsStatusAndSummary) {
  const auto id = log().start("rex", "dog-1", SessionKind::kHardware, start_);
  SessionInfo live = log().info(id);
  EXPECT_EQ(live.status, SessionStatus::kLive);
  EXPECT_EQ(live.robot, "dog-1");
  EXPECT_EQ(live.kind, SessionKind::kHardware);
  EXPECT_EQ(live.start_version, start_);
  EXPECT_GT(live.started_unix_ms, 0);
  log().end(id, SessionStatus::kEnded, start_, R"({"distance_m": 1.5})");
  const SessionInfo ended = log().info(id);
  EXPECT_EQ(ended.status, SessionStatus::kEnded);
  EXPECT_EQ(ended.end_version, start_);
  EXPECT_EQ(ended.summary_json, R"({"distance_m": 1.5})");
  EXPECT_GE(ended.ended_unix_ms, ended.started_unix_ms);
  EXPECT_EQ(log().of_brain("rex").size(), 1u);
}

TEST_F(Sessions, FramesReadBackExactlyInOrder) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  for (const auto& b : batches_) EXPECT_TRUE(log().append(id, b));
  const auto frames = log().frames(id);
  ASSERT_EQ(frames.size(), 500u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].SerializeAsString(),
              batches_[i / 50].frames(static_cast<int>(i % 50)).SerializeAsString())
        << i;
  }
  EXPECT_EQ(log().info(id).frame_count, 500);
}

TEST_F(Sessions, ABatchSentTwiceIsStoredOnce) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  EXPECT_TRUE(log().append(id, batches_[0]));
  const auto bytes = log().info(id).stored_bytes;
  EXPECT_FALSE(log().append(id, batches_[0]));
  EXPECT_EQ(log().info(id).stored_bytes, bytes);
  EXPECT_EQ(log().frames(id).size(), 50u);
}

TEST_F(Sessions, ABatchThatOverlapsStoredFramesWithOtherContentIsAConflictNamingTheFrame) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  log().append(id, batches_[0]);
  proto::FrameBatch changed = batches_[0];
  changed.mutable_frames(3)->set_dopamine(9.0f);
  try {
    log().append(id, changed);
    ADD_FAILURE() << "a changed frame was stored";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kConflict) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 3 differs"), std::string::npos) << e.what();
  }
  // A change past the stored frames is refused too, and nothing of the batch is stored.
  proto::FrameBatch longer;
  longer.set_first_sequence(40);
  for (int i = 40; i < 60; ++i) *longer.add_frames() = batches_[i / 50].frames(i % 50);
  longer.mutable_frames(5)->set_reward(-1.0f);  // frame 45
  EXPECT_THROW(log().append(id, longer), Error);
  EXPECT_EQ(log().frames(id).size(), 50u);
}

// Frames from batches [lo, hi) of batches_, cut as one batch.
proto::FrameBatch cut(const std::vector<proto::FrameBatch>& batches, int lo, int hi) {
  proto::FrameBatch out;
  out.set_first_sequence(static_cast<std::uint64_t>(lo));
  for (int i = lo; i < hi; ++i) *out.add_frames() = batches[i / 50].frames(i % 50);
  return out;
}

TEST_F(Sessions, TheSameFramesCutIntoOtherBatchesAreStoredOnce) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  ASSERT_TRUE(log().append(id, batches_[0]));             // 0-49
  EXPECT_TRUE(log().append(id, cut(batches_, 25, 75)));   // 50-74 are new
  EXPECT_FALSE(log().append(id, cut(batches_, 10, 60)));  // all stored
  EXPECT_FALSE(log().append(id, cut(batches_, 0, 75)));
  ASSERT_TRUE(log().append(id, cut(batches_, 100, 110)));
  EXPECT_TRUE(log().append(id, cut(batches_, 70, 120)));  // fills 75-99 and 110-119
  const auto frames = log().frames(id);
  ASSERT_EQ(frames.size(), 120u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].SerializeAsString(),
              batches_[i / 50].frames(static_cast<int>(i % 50)).SerializeAsString())
        << i;
  }
  EXPECT_EQ(log().info(id).frame_count, 120);
}

TEST_F(Sessions, RangesBySequenceAndByTime) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  for (const auto& b : batches_) log().append(id, b);
  const auto by_sequence = log().frames(id, FrameRange{120, 179});
  ASSERT_EQ(by_sequence.size(), 60u);
  EXPECT_EQ(by_sequence.front().sequence(), 120u);
  EXPECT_EQ(by_sequence.back().sequence(), 179u);
  FrameRange seconds;
  seconds.from_s = 2.0;  // frames every 20 ms: sequences 100..149
  seconds.to_s = 2.99;
  const auto by_time = log().frames(id, seconds);
  ASSERT_EQ(by_time.size(), 50u);
  EXPECT_EQ(by_time.front().sequence(), 100u);
}

TEST_F(Sessions, CsvHasAHeaderAndOneLinePerFrame) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  log().append(id, batches_[0]);
  std::ostringstream csv;
  log().export_csv(id, csv, FrameRange{0, 9});
  std::istringstream lines(csv.str());
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("sequence,time_s,joint_angle_rad_0,", 0), 0u) << header;
  const auto columns = std::count(header.begin(), header.end(), ',');
  int rows = 0;
  while (std::getline(lines, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << line;
    EXPECT_EQ(line.rfind(std::to_string(rows) + ",", 0), 0u) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 10);
}

TEST_F(Sessions, ABulkReadReadsTheSameFramesAndTheLogStoresAfterIt) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  for (const auto& b : batches_) log().append(id, b);
  const auto plain = log().frames(id);
  std::vector<proto::Frame> mapped;
  {
    const SessionLog::BulkRead bulk(log());
    const SessionLog::BulkRead nested(log());
    mapped = log().frames(id, FrameRange{100});
  }
  ASSERT_EQ(mapped.size(), plain.size() - 100);
  for (std::size_t i = 0; i < mapped.size(); ++i)
    EXPECT_EQ(mapped[i].SerializeAsString(), plain[i + 100].SerializeAsString());
  proto::FrameBatch more;
  more.set_first_sequence(plain.size());
  *more.add_frames() = plain.back();
  more.mutable_frames(0)->set_sequence(plain.size());
  EXPECT_TRUE(log().append(id, more));
  EXPECT_EQ(log().frames(id).size(), plain.size() + 1);
}

TEST_F(Sessions, CsvShowsTheSpikeBitsAsHex) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  proto::FrameBatch batch;
  proto::Frame* f = batch.add_frames();
  f->set_sequence(0);
  f->set_spikes(std::string("\x01\xff\x00\xa5", 4));
  log().append(id, batch);
  std::ostringstream csv;
  log().export_csv(id, csv);
  std::istringstream lines(csv.str());
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  const auto column = [](const std::string& line, int index) {
    std::istringstream in(line);
    std::string cell;
    for (int i = 0; i <= index; ++i) std::getline(in, cell, ',');
    return cell;
  };
  int spikes = 0;
  for (std::istringstream in(header); std::getline(in, header, ',') && header != "spikes";)
    ++spikes;
  EXPECT_EQ(column(row, spikes), "01ff00a5");
}

TEST_F(Sessions, BadInputGivesTypedErrors) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  EXPECT_THROW(log().start("fido", "dog-1", SessionKind::kSim, start_), Error);
  EXPECT_THROW(log().start("rex", "Dog 1", SessionKind::kSim, start_), Error);
  EXPECT_THROW(log().start("rex", "dog-1", SessionKind::kSim, std::string(64, 'c')), Error);
  EXPECT_THROW(log().append(id, proto::FrameBatch{}), Error);  // empty
  proto::FrameBatch gap = batches_[0];
  gap.mutable_frames(10)->set_sequence(99);
  EXPECT_THROW(log().append(id, gap), Error);
  EXPECT_THROW(log().append(id + 100, batches_[0]), Error);
  EXPECT_THROW(log().end(id, SessionStatus::kEnded, "", "not json"), Error);
  log().end(id, SessionStatus::kAborted, "", "{}");
  try {
    log().append(id, batches_[0]);
    ADD_FAILURE() << "an aborted session took frames";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("aborted"), std::string::npos) << e.what();
  }
  EXPECT_THROW(log().end(id, SessionStatus::kEnded, "", "{}"), Error);
}

void expect_invalid(const std::function<void()>& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "accepted " << what;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument) << what << ": " << e.what();
  }
}

// The summary is parsed as JSON, not checked for braces.
TEST_F(Sessions, ASummaryThatIsNotOneJsonObjectIsRefused) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  for (const char* bad : {"{garbage}", "{\"a\": }", "[1, 2]", "{} {}", "", "\"text\""}) {
    expect_invalid([&] { log().end(id, SessionStatus::kEnded, "", bad); }, bad);
  }
  EXPECT_EQ(log().info(id).status, SessionStatus::kLive);
  log().end(id, SessionStatus::kEnded, "", R"({"distance_m": 1.5, "falls": 0})");
}

// Sequence numbers cannot wrap around 2^64 or leave SQLite's signed range, and a frame's
// time must be a number the range reads can compare and every reader can hold.
TEST_F(Sessions, SequencesThatWouldWrapAndTimesThatAreNotNumbersAreRefused) {
  const auto id = log().start("rex", "dog-1", SessionKind::kSim, start_);
  const auto batch_at = [&](std::uint64_t first, int frames) {
    proto::FrameBatch b;
    b.set_first_sequence(first);
    for (int i = 0; i < frames; ++i) {
      *b.add_frames() = batches_[0].frames(i);
      b.mutable_frames(i)->set_sequence(first + static_cast<std::uint64_t>(i));  // may wrap
    }
    return b;
  };
  expect_invalid([&] { log().append(id, batch_at(UINT64_MAX - 1, 3)); }, "a wrapping batch");
  expect_invalid([&] { log().append(id, batch_at(1ull << 63, 1)); }, "a sequence past 2^63");
  expect_invalid([&] { log().append(id, batch_at(kMaxFrameSequence, 2)); },
                 "a batch past the last sequence");
  proto::FrameBatch no_time = batch_at(0, 3);
  no_time.mutable_frames(1)->set_time_s(std::numeric_limits<double>::quiet_NaN());
  expect_invalid([&] { log().append(id, no_time); }, "a NaN time");
  // A time every reader can hold: seconds since the session started, 0 to kMaxFrameTimeS.
  for (const double t : {-1.0, -1e-300, kMaxFrameTimeS * (1 + 1e-15), 1e300, 1e308}) {
    proto::FrameBatch odd = batch_at(0, 3);
    odd.mutable_frames(2)->set_time_s(t);
    expect_invalid([&] { log().append(id, odd); }, "time_s " + std::to_string(t));
  }
  // Reads by time pick a batch by its first and last frame: a time that goes back would
  // hide frames from them.
  proto::FrameBatch backwards = batch_at(0, 3);
  backwards.mutable_frames(0)->set_time_s(5.0);
  backwards.mutable_frames(1)->set_time_s(1.0);
  backwards.mutable_frames(2)->set_time_s(3.0);
  expect_invalid([&] { log().append(id, backwards); }, "times that go back");
  EXPECT_EQ(log().info(id).frame_count, 0);
  // The last sequence number and the edges of time are fine, and read back.
  proto::FrameBatch edges = batch_at(0, 2);
  edges.mutable_frames(0)->set_time_s(0);
  edges.mutable_frames(1)->set_time_s(kMaxFrameTimeS);
  EXPECT_TRUE(log().append(id, edges));
  EXPECT_TRUE(log().append(id, batch_at(kMaxFrameSequence, 1)));
  const auto frames = log().frames(id);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[1].time_s(), kMaxFrameTimeS);
  EXPECT_EQ(frames[2].sequence(), kMaxFrameSequence);
}

}  // namespace
}  // namespace flocke::storage

namespace flocke::storage {
namespace {

TEST_F(Sessions, ManyBatchesOfManySessionsCommitTogetherEachWithItsOwnResult) {
  const auto a = log().start("rex", "dog-1", SessionKind::kSim, start_);
  const auto b = log().start("rex", "dog-2", SessionKind::kSim, start_);
  ASSERT_TRUE(log().append(a, batches_[0]));
  proto::FrameBatch clash = batches_[1];
  clash.mutable_frames(0)->set_reward(42.0f);
  ASSERT_TRUE(log().append(b, clash));
  std::vector<BatchAppend> group(5);
  const std::pair<std::int64_t, const proto::FrameBatch*> sent[] = {
      {a, &batches_[0]},  // a resend
      {a, &batches_[1]},
      {b, &batches_[1]},  // other content at stored frames
      {b, &batches_[2]},
      {9999, &batches_[0]}};
  for (std::size_t i = 0; i < group.size(); ++i) {
    group[i].session = sent[i].first;
    group[i].batch = sent[i].second;
  }
  log().append_all(group);
  EXPECT_FALSE(group[0].stored);
  EXPECT_FALSE(group[0].error);
  EXPECT_TRUE(group[1].stored);
  ASSERT_TRUE(group[2].error);
  EXPECT_EQ(group[2].error->kind(), ErrorKind::kConflict);
  EXPECT_TRUE(group[3].stored);
  ASSERT_TRUE(group[4].error);
  EXPECT_EQ(group[4].error->kind(), ErrorKind::kNotFound);
  EXPECT_EQ(log().info(a).frame_count, 100);
  EXPECT_EQ(log().info(b).frame_count, 100);
}

TEST_F(Sessions, AnInterruptedSessionKeepsItsFramesTakesNoneUntilResumedThenGoesOn) {
  const auto id = log().start("rex", "dog-1", SessionKind::kHardware, start_);
  ASSERT_TRUE(log().append(id, batches_[0]));
  EXPECT_EQ(log().interrupt_live(), 1);
  EXPECT_EQ(log().info(id).status, SessionStatus::kInterrupted);
  EXPECT_EQ(log().info(id).frame_count, 50);
  try {
    log().append(id, batches_[1]);
    FAIL() << "an interrupted session took frames";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("resume"), std::string::npos) << e.what();
  }
  log().resume(id);
  EXPECT_EQ(log().info(id).status, SessionStatus::kLive);
  EXPECT_TRUE(log().append(id, batches_[1]));
  log().end(id, SessionStatus::kEnded, "", "{}");
  EXPECT_THROW(log().resume(id), Error);
  EXPECT_EQ(log().interrupt_live(), 0);
}

TEST_F(Sessions, ListFiltersByBrainRobotAndLiveness) {
  reg_->create_brain("max", "freenove", "freenove-560", state_.topology_fingerprint());
  const auto a = log().start("rex", "dog-1", SessionKind::kSim, start_);
  const auto b = log().start("rex", "dog-2", SessionKind::kSim, start_);
  const auto c = log().start("max", "dog-1", SessionKind::kSim, "");
  log().end(a, SessionStatus::kEnded, "", "{}");
  const auto ids = [](const std::vector<SessionInfo>& v) {
    std::vector<std::int64_t> out;
    for (const auto& s : v) out.push_back(s.id);
    return out;
  };
  EXPECT_EQ(ids(log().list({})), (std::vector<std::int64_t>{c, b, a}));
  SessionFilter of_rex;
  of_rex.brain = "rex";
  EXPECT_EQ(ids(log().list(of_rex)), (std::vector<std::int64_t>{b, a}));
  SessionFilter of_dog;
  of_dog.robot = "dog-1";
  EXPECT_EQ(ids(log().list(of_dog)), (std::vector<std::int64_t>{c, a}));
  SessionFilter live;
  live.live_only = true;
  EXPECT_EQ(ids(log().list(live)), (std::vector<std::int64_t>{c, b}));
  SessionFilter one;
  one.limit = 1;
  EXPECT_EQ(ids(log().list(one)), (std::vector<std::int64_t>{c}));
}

}  // namespace
}  // namespace flocke::storage
