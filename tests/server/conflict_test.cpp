// Two writers on one head: exactly one push wins, the other is a conflict naming both
// versions, and nothing that was acknowledged is lost; asked to, the loser is kept as a
// branch instead.
#include <barrier>
#include <thread>

#include "server_fixture.h"

namespace flocke {
namespace {

class Conflict : public testing::ServerTest {
 protected:
  proto::Request push_request(const proto::BrainState& state, const std::string& parent,
                              std::uint64_t steps, const std::string& branch = "") {
    proto::Request r;
    auto* p = r.mutable_push();
    p->set_brain("rex");
    *p->mutable_state() = state;
    p->mutable_state()->mutable_counters()->set_total_steps(steps);
    p->set_parent(parent);
    p->set_branch_on_conflict(branch);
    return r;
  }
};

TEST_F(Conflict, TwoPushesOnTheSameHeadOneWinsTheOtherIsRefusedNamingBoth) {
  create_brain("rex");
  const std::string robot = add_robot("dog-1", {"rex"});
  auto a = connect(server_->admin_token());
  auto b = connect(robot);
  std::vector<std::string> winners;
  for (int round = 0; round < 10; ++round) {
    const proto::Pulled head = pull(*a, "rex");
    const std::string parent = head.version().id();
    std::barrier start(2);
    std::optional<proto::Response> answers[2];
    std::optional<Error> errors[2];
    const auto push = [&](int who, client::ServerConnection& c) {
      const auto request = push_request(head.state(), parent, 1000u * round + 10u + who);
      start.arrive_and_wait();
      try {
        answers[who] = c.call(request);
      } catch (const Error& e) {
        errors[who] = e;
      }
    };
    std::thread ta(push, 0, std::ref(*a)), tb(push, 1, std::ref(*b));
    ta.join();
    tb.join();
    ASSERT_EQ(answers[0].has_value() + answers[1].has_value(), 1) << "round " << round;
    const int winner = answers[0] ? 0 : 1;
    const int loser = 1 - winner;
    const std::string won = answers[winner]->pushed().version().id();
    EXPECT_EQ(answers[winner]->pushed().ref(), "head");
    ASSERT_TRUE(errors[loser]);
    EXPECT_EQ(errors[loser]->kind(), ErrorKind::kConflict);
    const std::string message = errors[loser]->what();
    EXPECT_NE(message.find(won), std::string::npos) << message;
    EXPECT_NE(message.find(parent), std::string::npos) << message;
    winners.push_back(won);
  }
  // Every acknowledged push is in the history, in order, each on the one before.
  proto::Request log;
  log.mutable_brain_log()->set_brain("rex");
  const auto versions = admin_->call(log).versions().versions();
  ASSERT_EQ(versions.size(), winners.size() + 1);  // and the created version
  for (std::size_t i = 0; i < winners.size(); ++i)
    EXPECT_EQ(versions[static_cast<int>(winners.size() - 1 - i)].id(), winners[i]);
  EXPECT_EQ(pull(*admin_, "rex").version().id(), winners.back());
}

TEST_F(Conflict, ALosingPushAskedToBranchIsKeptUnderItsBranch) {
  const std::string first = create_brain("rex");
  const proto::Pulled head = pull(*admin_, "rex");
  const auto won = admin_->call(push_request(head.state(), first, 100)).pushed();
  const auto kept = admin_->call(push_request(head.state(), first, 200, "dog-1-wip")).pushed();
  EXPECT_EQ(kept.ref(), "dog-1-wip");
  EXPECT_NE(kept.version().id(), won.version().id());
  EXPECT_EQ(pull(*admin_, "rex").version().id(), won.version().id()) << "head moved to the loser";
  EXPECT_EQ(pull(*admin_, "rex", "dog-1-wip").version().id(), kept.version().id());
}

}  // namespace
}  // namespace flocke
