// Training jobs on the server: one submitted from the CLI runs, two watchers follow its
// progress at once, and it ends as a new version and a sim session with every frame; a
// cancelled job leaves no version; a job whose server was killed runs again after its
// lease, and a queued one runs when a server with workers starts.
#include <nlohmann/json.hpp>

#include <future>
#include <thread>

#include "server_fixture.h"

namespace flocke {
namespace {

class Jobs : public testing::ServerTest {
 protected:
  std::vector<std::string> server_flags() override {
    const auto config = dir_ / "server.toml";
    std::ofstream(config) << "job_lease_s = 2\n";
    return {"--config", config.string()};
  }
  testing::CommandResult flocke(std::vector<std::string> args) {
    std::vector<std::string> all = {FLOCKE_CLI_BINARY, "--server", server_->address(), "--token",
                                    server_->admin_token()};
    all.insert(all.end(), args.begin(), args.end());
    return testing::run_command(all, dir_);
  }
  proto::Job job(std::int64_t id) {
    proto::Request r;
    r.mutable_show_job()->set_job_id(id);
    return admin_->call(r).job();
  }
  int versions(const std::string& brain) {
    proto::Request r;
    r.mutable_brain_log()->set_brain(brain);
    return admin_->call(r).versions().versions_size();
  }
  std::int64_t submit(const std::string& brain, long steps) {
    proto::Request r;
    r.mutable_submit_job()->set_brain(brain);
    r.mutable_submit_job()->set_steps(steps);
    return admin_->call(r).job().id();
  }
  proto::Job wait_until(std::int64_t id, const std::function<bool(const proto::Job&)>& done,
                        std::chrono::seconds limit = std::chrono::seconds(60)) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    proto::Job j = job(id);
    while (!done(j) && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      j = job(id);
    }
    return j;
  }
};

TEST_F(Jobs, AJobFromTheCliStreamsProgressToTwoWatchersAndEndsAsAVersionAndASimSession) {
  const std::string base = create_brain("rex");
  const auto submitted =
      flocke({"job", "submit", "rex", "--steps", "3000", "--seed", "4", "--json"});
  ASSERT_EQ(submitted.status, 0) << submitted.err;
  const std::string id = nlohmann::json::parse(submitted.out)["id"];
  auto watch = [&] { return flocke({"job", "watch", id, "--json"}); };
  auto first = std::async(std::launch::async, watch);
  auto second = std::async(std::launch::async, watch);
  const auto a = first.get(), b = second.get();
  for (const auto* w : {&a, &b}) {
    EXPECT_EQ(w->status, 0) << w->err;
    // Progress lines, then the job: at least a few of the run's 100 progress reports.
    EXPECT_GE(std::count(w->out.begin(), w->out.end(), '\n'), 5) << w->out;
    EXPECT_NE(w->out.find("\"status\":\"succeeded\""), std::string::npos) << w->out;
  }
  const proto::Job done = job(std::stoll(id));
  EXPECT_EQ(done.status(), "succeeded");
  EXPECT_EQ(done.base_version(), base);
  const proto::Pulled head = pull(*admin_, "rex");
  EXPECT_EQ(head.version().id(), done.result_version());
  EXPECT_EQ(head.version().parents(0), base);
  EXPECT_EQ(head.version().author_kind(), "job");
  EXPECT_EQ(head.state().counters().total_steps(), 3000u);
  proto::Request show;
  show.mutable_show_session()->set_session_id(done.session_id());
  const proto::Session session = admin_->call(show).session();
  EXPECT_EQ(session.kind(), "sim");
  EXPECT_EQ(session.status(), "ended");
  EXPECT_EQ(session.frame_count(), 3000);
  EXPECT_EQ(session.end_version(), done.result_version());
}

TEST_F(Jobs, ACancelledJobLeavesNoVersionAndItsSessionAborted) {
  create_brain("rex");
  const std::int64_t id = submit("rex", 2'000'000);
  const proto::Job running = wait_until(id, [](const proto::Job& j) { return j.progress() > 0; });
  ASSERT_EQ(running.status(), "running");
  proto::Request cancel;
  cancel.mutable_cancel_job()->set_job_id(id);
  admin_->call(cancel);
  const proto::Job ended = wait_until(id, [&](const proto::Job& j) {
    if (j.session_id() == 0) return false;
    proto::Request show;
    show.mutable_show_session()->set_session_id(j.session_id());
    return admin_->call(show).session().status() == "aborted";
  });
  EXPECT_EQ(ended.status(), "cancelled");
  EXPECT_TRUE(ended.result_version().empty());
  EXPECT_EQ(versions("rex"), 1) << "a cancelled job left a version";
}

TEST_F(Jobs, AJobWhoseServerWasKilledRunsAgainOnceItsLeaseRunsOut) {
  create_brain("rex");
  const std::int64_t id = submit("rex", 400'000);
  ASSERT_EQ(wait_until(id, [](const proto::Job& j) { return j.progress() > 0; }).status(),
            "running");
  admin_.reset();
  server_->kill_now();
  server_->restart();
  admin_ = connect(server_->admin_token());
  // Cancel the long run once its second attempt has it, to keep the test short.
  const proto::Job again = wait_until(
      id, [](const proto::Job& j) { return j.attempts() >= 2; }, std::chrono::seconds(30));
  EXPECT_EQ(again.attempts(), 2);
  EXPECT_EQ(again.status(), "running");
  proto::Request sessions;
  sessions.mutable_list_sessions()->set_robot("job-" + std::to_string(id));
  auto list = admin_->call(sessions).sessions().sessions();
  for (int i = 0; i < 200 && list.size() < 2; ++i) {  // the second attempt is setting up
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    list = admin_->call(sessions).sessions().sessions();
  }
  ASSERT_EQ(list.size(), 2);
  EXPECT_EQ(list[1].status(), "aborted") << "the lost attempt's session is left live";
  proto::Request cancel;
  cancel.mutable_cancel_job()->set_job_id(id);
  admin_->call(cancel);
}

TEST_F(Jobs, AJobQueuedWithoutWorkersRunsWhenAServerWithWorkersStarts) {
  create_brain("rex");
  admin_.reset();
  server_->stop();
  server_.reset();
  server_.emplace(dir_ / "data", std::vector<std::string>{"--workers", "0"});
  admin_ = connect(server_->admin_token());
  const std::int64_t id = submit("rex", 500);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(job(id).status(), "queued");
  admin_.reset();
  server_->stop();
  server_.reset();
  server_.emplace(dir_ / "data");
  admin_ = connect(server_->admin_token());
  EXPECT_EQ(wait_until(id, [](const proto::Job& j) { return j.status() == "succeeded"; }).status(),
            "succeeded");
  EXPECT_EQ(versions("rex"), 2);
}

TEST_F(Jobs, TheJobListNamesEachJobsSessionAsShowJobDoes) {
  create_brain("rex");
  const std::int64_t id = submit("rex", 300);
  const proto::Job done =
      wait_until(id, [](const proto::Job& j) { return j.status() == "succeeded"; });
  ASSERT_NE(done.session_id(), 0);
  proto::Request list;
  list.mutable_list_jobs();
  const proto::JobList jobs = admin_->call(list).jobs();
  ASSERT_EQ(jobs.jobs_size(), 1);
  EXPECT_EQ(jobs.jobs(0).session_id(), done.session_id());
}

}  // namespace
}  // namespace flocke
