// What a push must be before anything is stored: named tensors of one value type, finite
// values, a name the manifest can encode, an author, a message of bounded size, and (with
// core's check, as the server passes it) a state a brain can restore. A refused push
// leaves the head and the store as they were.
#include <limits>

#include "core/brain_state.h"
#include "storage_fixtures.h"

namespace flocke::storage {
namespace {

class PushValidation : public testing::StoreWithBrain {
 protected:
  // Pushes `state` on the head and expects `kind`, with `word` in the message; then checks
  // that nothing moved or was stored.
  void expect_refused(const proto::BrainState& state, ErrorKind kind, const std::string& word,
                      const PushOptions* options = nullptr) {
    const StoreSize before = reg_->size();
    PushOptions o{first_, testing::robot(), "session", {}, {}, {}};
    try {
      reg_->push("rex", state, options ? *options : o);
      ADD_FAILURE() << "accepted a push that should fail with '" << word << "'";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), kind) << e.what();
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
    EXPECT_EQ(reg_->ref("rex", "head"), first_);
    EXPECT_EQ(reg_->size().chunks, before.chunks);
    EXPECT_EQ(reg_->size().versions, before.versions);
    EXPECT_EQ(reg_->checkout(first_).SerializeAsString(), state_.SerializeAsString());
  }
  proto::BrainState with_extra(const std::string& name) {
    proto::BrainState s = state_;
    proto::Tensor* t = s.add_tensors();
    t->set_name(name);
    t->add_floats(1.0f);
    return s;
  }
};

// A 70,000-byte name does not fit the manifest's 16-bit length: once accepted, the head
// could not be checked out again.
TEST_F(PushValidation, ATensorNameTooLongForTheManifestIsRefused) {
  expect_refused(with_extra(std::string(70000, 'x')), ErrorKind::kTooLarge, "name");
  expect_refused(with_extra(std::string(257, 'x')), ErrorKind::kTooLarge, "name");
  const auto fine = reg_->push("rex", with_extra(std::string(256, 'x')),
                               PushOptions{first_, testing::robot(), "", {}, {}, {}});
  EXPECT_EQ(reg_->checkout(fine.version.id).tensors_size(), state_.tensors_size() + 1);
}

TEST_F(PushValidation, NamesThatAreEmptyTwiceOrUnprintableAreRefused) {
  expect_refused(with_extra(""), ErrorKind::kInvalidArgument, "no name");
  expect_refused(with_extra("snn.v"), ErrorKind::kInvalidArgument, "snn.v");
  expect_refused(with_extra("a name"), ErrorKind::kInvalidArgument, "control");
  expect_refused(with_extra(std::string("bell\a")), ErrorKind::kInvalidArgument, "control");
}

// The manifest records one value type a tensor: floats and ints together would lose one.
TEST_F(PushValidation, ATensorOfMixedValueTypesIsRefusedNamingIt) {
  proto::BrainState mixed = with_extra("mixed");
  mixed.mutable_tensors(mixed.tensors_size() - 1)->add_ints(3);
  expect_refused(mixed, ErrorKind::kInvalidArgument, "mixed");
  proto::BrainState words = with_extra("words");
  words.mutable_tensors(words.tensors_size() - 1)->add_words(3);
  expect_refused(words, ErrorKind::kInvalidArgument, "words");
}

TEST_F(PushValidation, ANonFiniteValueIsRefusedNamingTheTensor) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    proto::BrainState s = state_;
    testing::tensor(s, "cerebellum.pf_weight")->set_floats(17, bad);
    expect_refused(s, ErrorKind::kInvalidArgument, "cerebellum.pf_weight");
  }
}

TEST_F(PushValidation, AnAuthorMessageOrSessionThatIsNotRightIsRefused) {
  PushOptions no_author{first_, Author{AuthorKind::kRobot, ""}, "", {}, {}, {}};
  expect_refused(state_, ErrorKind::kInvalidArgument, "author", &no_author);
  PushOptions long_message{first_, testing::robot(), std::string(5000, 'm'), {}, {}, {}};
  expect_refused(state_, ErrorKind::kTooLarge, "message", &long_message);
  PushOptions no_session{first_, testing::robot(), "", 999, {}, {}};
  expect_refused(state_, ErrorKind::kNotFound, "session", &no_session);
}

// With core's check_brain_state (what the server passes), a state of the right topology
// but a wrong shape is refused by the tensor's name, before anything is stored.
TEST_F(PushValidation, WithCoresCheckAStateABrainCannotRestoreIsRefused) {
  reg_.reset();
  RegistryOptions options = testing::options_with(clock_);
  options.check_state = check_brain_state;
  reg_.emplace(store_path(), options);
  proto::BrainState short_weights = state_;
  testing::tensor(short_weights, "cerebellum.pf_weight")->mutable_floats()->RemoveLast();
  expect_refused(short_weights, ErrorKind::kInvalidArgument, "cerebellum.pf_weight");
  proto::BrainState no_gate = state_;
  testing::tensor(no_gate, "gate.competence")->set_name("gate.competences");
  expect_refused(no_gate, ErrorKind::kInvalidArgument, "gate.competence");
  proto::BrainState next = state_;
  next.mutable_counters()->set_total_steps(3000);
  EXPECT_TRUE(
      reg_->push("rex", next, PushOptions{first_, testing::robot(), "", {}, {}, {}}).new_version);
}

}  // namespace
}  // namespace flocke::storage
