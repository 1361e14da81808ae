// Several viewers on one live session: each gets the frames as they are stored; one that
// never reads is skipped (its queue is bounded) and the robot's stream goes on at full
// speed, every frame acknowledged. /healthz and /metrics tell what happened.
#include <sys/socket.h>

#include <future>
#include <thread>

#include "client/lib/session_stream.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "raw_client.h"
#include "server_fixture.h"
#include "server_probes.h"

namespace flocke {
namespace {

using testing::http_get;
using testing::metric;

class Viewers : public testing::ServerTest {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "viewer_queue_bytes = 1048576\n";  // felt within a short test
    return {"--config", config.string()};
  }
};

TEST_F(Viewers, TwoViewersGetTheFramesAStalledOneIsSkippedAndTheRobotIsNotSlowed) {
  auto stream = start_robot_stream(200);

  // A viewer that subscribes and then never reads a byte.
  testing::RawClient stalled(server_->port(), 4096);
  stalled.hello(server_->admin_token());
  ASSERT_TRUE(stalled.read());
  proto::Request watch;
  watch.mutable_watch_session()->set_session_id(stream->id());
  stalled.send_request(2, watch);

  std::atomic<std::uint64_t> seen[2] = {0, 0};
  std::vector<std::unique_ptr<client::ServerConnection>> viewers;
  for (int v = 0; v < 2; ++v) {
    viewers.push_back(connect(server_->admin_token()));
    viewers.back()
        ->send_watch(watch,
                     [&seen, v](const proto::Event& e) {
                       if (e.has_frames())
                         seen[v] += static_cast<std::uint64_t>(e.frames().frames_size());
                     })
        .get();
  }
  constexpr std::uint64_t kFrames = 60000;  // ~12 MB of frame events per viewer
  for (std::uint64_t i = 0; i < kFrames; ++i) {
    proto::Frame f;
    f.set_sequence(i);
    f.set_time_s(0.005 * static_cast<double>(i + 1));
    for (int j = 0; j < 12; ++j) {
      f.add_joint_angle_rad(0.001f * static_cast<float>((i + static_cast<std::uint64_t>(j)) % 997));
      f.add_command(0.002f * static_cast<float>(j));
    }
    stream->add(f);
    // A fast robot (a batch per 5 ms, 40 times 50 Hz), paced so a busy machine's viewer
    // threads keep up; the stalled viewer falls behind all the same.
    if (i % 200 == 199) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Brain brain(BrainConfig{});
  const auto end = stream->finish(save_brain_state(brain), "{}", std::chrono::seconds(60));
  EXPECT_EQ(end.frames_stored, static_cast<std::int64_t>(kFrames));
  for (int i = 0; i < 200 && (seen[0] < kFrames || seen[1] < kFrames); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(seen[0].load(), kFrames) << "a reading viewer missed frames";
  EXPECT_EQ(seen[1].load(), kFrames) << "a reading viewer missed frames";

  const std::string page = http_get(server_->http_port(), "/metrics");
  EXPECT_NE(page.find("200 OK"), std::string::npos) << page;
  EXPECT_GT(metric(page, "flocke_events_skipped_total"), 0) << "the stalled viewer was not skipped";
  EXPECT_EQ(metric(page, "flocke_frames_received_total"), static_cast<double>(kFrames));
  EXPECT_GE(metric(page, "flocke_batch_ack_seconds_count"), static_cast<double>(kFrames / 200));
  EXPECT_NE(page.find("flocke_batch_ack_seconds_bucket{le=\"+Inf\"}"), std::string::npos);
  EXPECT_GE(metric(page, "flocke_store_bytes"), 1);
  // 60,000 frames take the log past 1000 pages: the pool's thread checkpointed it.
  EXPECT_GE(metric(page, "flocke_store_checkpoints_total"), 1);
  EXPECT_EQ(metric(page, "flocke_store_checkpoint_failures_total"), 0);
  EXPECT_NE(http_get(server_->http_port(), "/healthz").find("\r\n\r\nok"), std::string::npos);
  EXPECT_NE(http_get(server_->http_port(), "/nothing").find("404"), std::string::npos);
}

}  // namespace
}  // namespace flocke
