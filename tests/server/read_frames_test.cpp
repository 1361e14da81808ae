// ReadFrames: a session's stored frames come back exactly as they were appended (every
// float bit, NaN payloads and -0 included), in order, a page at a time, past gaps, within
// the reply caps; who may read them is who may read the session.
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>

#include "server_fixture.h"

namespace flocke {
namespace {

float float_of_bits(std::uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// Frames [first, first + count) whose floats are random bit patterns, some of them NaNs with
// payloads, denormals and -0, which text would not carry.
std::vector<proto::Frame> odd_frames(std::uint64_t first, int count, std::uint32_t seed) {
  std::mt19937 bits(seed);
  std::vector<proto::Frame> out(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    proto::Frame& f = out[static_cast<std::size_t>(i)];
    f.set_sequence(first + static_cast<std::uint64_t>(i));
    f.set_time_s(0.005 * static_cast<double>(first + static_cast<std::uint64_t>(i)));
    for (int j = 0; j < 12; ++j) {
      f.add_joint_angle_rad(float_of_bits(bits()));
      f.add_joint_velocity_rad_s(float_of_bits(bits()));
      f.add_command(float_of_bits(bits()));
    }
    f.set_pitch_rad(float_of_bits(0x7fc01234u));  // a NaN with a payload
    f.set_roll_rad(-0.0f);
    f.set_height_m(float_of_bits(1u));  // the smallest denormal
    f.set_dt_s(0.005f);
    f.set_episode_reset(i % 97 == 0);
  }
  return out;
}

class ReadFrames : public testing::ServerTest {
 protected:
  std::int64_t start_session(client::ServerConnection& c) {
    proto::Request r;
    r.mutable_start_session()->set_brain("rex");
    return c.call(r).session_started().session().id();
  }
  void append(client::ServerConnection& c, std::int64_t session,
              const std::vector<proto::Frame>& frames) {
    proto::Request r;
    r.mutable_append_frames()->set_session_id(session);
    auto* batch = r.mutable_append_frames()->mutable_batch();
    batch->set_first_sequence(frames.front().sequence());
    for (const auto& f : frames) *batch->add_frames() = f;
    ASSERT_TRUE(c.call(r).frames_ack().stored());
  }
  proto::Request read(std::int64_t session, std::uint64_t from, std::uint32_t limit) {
    proto::Request r;
    r.mutable_read_frames()->set_session_id(session);
    r.mutable_read_frames()->set_from_sequence(from);
    r.mutable_read_frames()->set_limit(limit);
    return r;
  }
  // Every frame from 0 on, in pages of `limit`; the page sizes go to `pages`.
  std::vector<proto::Frame> read_all(client::ServerConnection& c, std::int64_t session,
                                     std::uint32_t limit, std::vector<int>* pages = nullptr) {
    std::vector<proto::Frame> out;
    std::uint64_t from = 0;
    for (;;) {
      const proto::FrameBatch page = c.call(read(session, from, limit)).frames();
      if (page.frames().empty()) {
        EXPECT_EQ(page.first_sequence(), from);
        return out;
      }
      EXPECT_EQ(page.first_sequence(), page.frames(0).sequence());
      if (pages) pages->push_back(page.frames_size());
      out.insert(out.end(), page.frames().begin(), page.frames().end());
      from = out.back().sequence() + 1;
    }
  }
};

void expect_same_frames(const std::vector<proto::Frame>& got,
                        const std::vector<proto::Frame>& sent) {
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    // The wire bytes hold every float's bits, so equal bytes are equal bits.
    ASSERT_EQ(got[i].SerializeAsString(), sent[i].SerializeAsString()) << "frame " << i;
  }
}

TEST_F(ReadFrames, FramesComeBackBitIdenticalInOrderPageByPage) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  std::vector<proto::Frame> sent;
  std::uint64_t next = 0;
  for (int size : {700, 1300, 500}) {
    const auto batch = odd_frames(next, size, static_cast<std::uint32_t>(next) + 1);
    append(*admin_, session, batch);
    sent.insert(sent.end(), batch.begin(), batch.end());
    next += static_cast<std::uint64_t>(size);
  }
  const auto one = read_all(*admin_, session, 0);  // 0 = 5000: one page
  expect_same_frames(one, sent);
  std::vector<int> pages;
  expect_same_frames(read_all(*admin_, session, 1000, &pages), sent);
  EXPECT_EQ(pages, (std::vector<int>{1000, 1000, 500}));
  ASSERT_TRUE(std::isnan(one[5].pitch_rad()));
  EXPECT_TRUE(std::signbit(one[5].roll_rad()));

  // From the middle of a batch, and past the end.
  const auto middle = admin_->call(read(session, 1234, 10)).frames();
  ASSERT_EQ(middle.frames_size(), 10);
  EXPECT_EQ(middle.first_sequence(), 1234u);
  EXPECT_EQ(middle.frames(9).SerializeAsString(), sent[1243].SerializeAsString());
  const auto after = admin_->call(read(session, 2500, 10)).frames();
  EXPECT_EQ(after.frames_size(), 0);
  EXPECT_EQ(after.first_sequence(), 2500u);
  EXPECT_EQ(admin_->call(read(session, UINT64_MAX, 0)).frames().frames_size(), 0);

  // An ended session reads the same.
  proto::Request end;
  end.mutable_end_session()->set_session_id(session);
  admin_->call(end);
  expect_same_frames(read_all(*admin_, session, 700), sent);
}

TEST_F(ReadFrames, APageGoesOnPastAGapAndStopsAtTheCap) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  const auto early = odd_frames(0, 100, 1);
  const auto late = odd_frames(90000, 100, 2);  // a lost stretch, far wider than a page
  append(*admin_, session, early);
  append(*admin_, session, late);
  const auto page = admin_->call(read(session, 100, 50)).frames();
  ASSERT_EQ(page.frames_size(), 50);
  EXPECT_EQ(page.first_sequence(), 90000u);
  EXPECT_EQ(page.frames(0).SerializeAsString(), late[0].SerializeAsString());
  auto both = early;
  both.insert(both.end(), late.begin(), late.end());
  expect_same_frames(read_all(*admin_, session, 0), both);

  // More than the 20000 a reply holds.
  const std::int64_t long_session = start_session(*admin_);
  for (std::uint64_t first = 0; first < 25000; first += 10000)
    append(*admin_, long_session,
           odd_frames(first, static_cast<int>(std::min<std::uint64_t>(10000, 25000 - first)), 3));
  const auto capped = admin_->call(read(long_session, 0, 100000)).frames();
  EXPECT_EQ(capped.frames_size(), 20000);
  EXPECT_EQ(capped.frames(19999).sequence(), 19999u);
}

TEST_F(ReadFrames, AViewerReadsARobotOnlyItsOwnSessions) {
  create_brain("rex");
  auto dog1 = connect(add_robot("dog-1", {"rex"}));
  auto dog2 = connect(add_robot("dog-2", {"rex"}));
  auto viewer = connect(add_principal("ana", "user", "viewer"));
  const std::int64_t session = start_session(*dog1);
  const auto sent = odd_frames(0, 40, 9);
  append(*dog1, session, sent);

  expect_same_frames(read_all(*viewer, session, 0), sent);
  expect_same_frames(read_all(*dog1, session, 0), sent);
  std::string message;
  EXPECT_EQ(error_of(*dog2, read(session, 0, 0), &message), ErrorKind::kPermissionDenied);
  EXPECT_NE(message.find("dog-1"), std::string::npos) << message;
  EXPECT_EQ(error_of(*admin_, read(session + 100, 0, 0)), ErrorKind::kNotFound);
}

// A small wire frame: the server sends fewer frames than asked rather than a reply it must
// refuse, and the pages still add up to the session.
class ReadFramesSmallWire : public ReadFrames {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "max_frame_bytes = 65536\n";
    return {"--config", config.string()};
  }
};

TEST_F(ReadFramesSmallWire, PagesStayInAFrame) {
  create_brain("rex");
  const std::int64_t session = start_session(*admin_);
  std::vector<proto::Frame> sent;
  for (std::uint64_t first = 0; first < 600; first += 100) {
    const auto batch = odd_frames(first, 100, static_cast<std::uint32_t>(first) + 5);
    append(*admin_, session, batch);
    sent.insert(sent.end(), batch.begin(), batch.end());
  }
  std::vector<int> pages;
  expect_same_frames(read_all(*admin_, session, 0, &pages), sent);
  EXPECT_GT(pages.size(), 1u);
  for (int n : pages) EXPECT_LT(n, 600);
}

}  // namespace
}  // namespace flocke
