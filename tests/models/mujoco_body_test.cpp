// The Freenove MJCF and the MuJoCo binding: it loads on MuJoCo 2.2.2 with the published
// mass, stands, reads joints by name, maps commands with the anatomical signs, matches the
// kit's IK stand pose, detects falls, ranges, drifts, and refuses bad files clearly.
#include "models/mujoco_body.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "core/spinal_cpg.h"
#include "models/world.h"

namespace flocke {
namespace {

std::filesystem::path models() { return models_directory(); }

MujocoBody freenove_in(const char* scene) {
  const BodyDescription d = freenove_description();
  return MujocoBody(World::load(models() / d.file, models() / "scenes" / scene), d);
}

void settle(MujocoBody& body, int steps) {
  MotorCommand stand;
  for (int i = 0; i < steps; ++i) {
    body.apply(stand);
    body.step();
  }
}

// A site's position in the base frame.
std::array<double, 3> in_base_frame(const MujocoBody& body, const char* site) {
  const mjModel* m = body.world().model();
  const mjData* d = body.world().data();
  const int s = mj_name2id(m, mjOBJ_SITE, site);
  const int b = mj_name2id(m, mjOBJ_BODY, "base");
  std::array<double, 3> world{}, local{};
  for (int i = 0; i < 3; ++i) world[i] = d->site_xpos[3 * s + i] - d->xpos[3 * b + i];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) local[r] += d->xmat[9 * b + 3 * c + r] * world[c];  // R^T v
  }
  return local;
}

TEST(FreenoveModel, LoadsWithThePublishedMassAndTimestep) {
  MujocoBody body = freenove_in("flat.xml");
  const mjModel* m = body.world().model();
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_GE(mass, 0.53);
  EXPECT_LE(mass, 0.62);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.005);
  EXPECT_EQ(m->nu, 12);
}

TEST(FreenoveModel, StandsOnFourFeetUnderTheStandCommand) {
  MujocoBody body = freenove_in("flat.xml");
  settle(body, 600);  // 3 s
  Sensors s;
  body.read(s);
  EXPECT_FALSE(s.fallen);
  EXPECT_GT(s.upright, 0.95f);
  EXPECT_NEAR(body.height(), freenove_description().stand_height_m, 0.01);
  EXPECT_EQ(body.feet_in_contact(), 4);
  for (float q : s.joint_angle_rad) EXPECT_LT(std::abs(q), 0.15f);
}

TEST(FreenoveModel, StandPoseIsTheKitsIkStandFootPoint) {
  MujocoBody body = freenove_in("flat.xml");
  // Foot relative to its hip, in the kit's IK frame: 10 mm forward, 99 mm down, 10 mm out.
  const auto fl = in_base_frame(body, "FL_foot");
  const auto fr = in_base_frame(body, "FR_foot");
  EXPECT_NEAR(fl[0] - 0.068, 0.010, 0.001);
  EXPECT_NEAR(fl[1] - 0.038, 0.010, 0.001);
  EXPECT_NEAR(-(fl[2] + 0.005), 0.099, 0.001);
  EXPECT_NEAR(fr[1] + 0.038, -0.010, 0.001);
}

TEST(FreenoveModel, JointsAreReadByNameNotByQposOffset) {
  MujocoBody body = freenove_in("flat.xml");
  const mjModel* m = body.world().model();
  mjData* d = body.world().data();
  d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "head_pan")]] = 0.5;  // before the legs in qpos
  d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "RL_knee")]] = 0.3;
  mj_forward(m, d);
  Sensors s;
  body.read(s);
  for (int j = 0; j < kMotorCount; ++j) {
    EXPECT_FLOAT_EQ(s.joint_angle_rad[j], j == joint_index(kRearLeft, kKnee) ? 0.3f : 0.0f) << j;
  }
}

TEST(FreenoveModel, CommandsFollowTheAnatomicalSigns) {
  MujocoBody body = freenove_in("flat.xml");
  const auto fl0 = in_base_frame(body, "FL_foot");
  const auto fr0 = in_base_frame(body, "FR_foot");
  const mjModel* m = body.world().model();
  mjData* d = body.world().data();
  auto set = [&](const char* joint, double q) {
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, joint)]] = q;
  };
  set("FL_pitch", 0.3);  // swings forward
  set("FR_yaw", 0.2);    // foot outward (to the right, -y)
  set("FL_yaw", 0.2);    // foot outward (to the left, +y)
  mj_forward(m, d);
  const auto fl1 = in_base_frame(body, "FL_foot");
  const auto fr1 = in_base_frame(body, "FR_foot");
  EXPECT_GT(fl1[0], fl0[0] + 0.01);
  EXPECT_GT(fl1[1], fl0[1] + 0.01);
  EXPECT_LT(fr1[1], fr0[1] - 0.01);
  set("FL_pitch", 0.0);
  set("FL_knee", 0.4);  // more flexion: the foot comes up towards the hip
  mj_forward(m, d);
  EXPECT_GT(in_base_frame(body, "FL_foot")[2], fl0[2] + 0.005);
}

TEST(FreenoveModel, ServoTracksTheCommandedOffset) {
  MujocoBody body = freenove_in("flat.xml");
  MotorCommand command;
  command.u[joint_index(kFrontRight, kPitch)] = 0.3f;
  for (int i = 0; i < 400; ++i) {
    body.apply(command);
    body.step();
  }
  Sensors s;
  body.read(s);
  EXPECT_NEAR(s.joint_angle_rad[joint_index(kFrontRight, kPitch)], 0.3f * JointUnits{}.pitch_rad,
              0.08f);
}

TEST(FreenoveModel, LyingOnItsSideIsFallen) {
  MujocoBody body = freenove_in("flat.xml");
  settle(body, 100);
  Sensors s;
  body.read(s);
  ASSERT_FALSE(s.fallen);
  mjData* d = body.world().data();
  d->qpos[3] = std::cos(0.5 * 1.6);  // rolled 92 degrees onto its right side
  d->qpos[4] = std::sin(0.5 * 1.6);
  d->qpos[5] = d->qpos[6] = 0.0;
  settle(body, 200);
  body.read(s);
  EXPECT_TRUE(s.fallen);
  EXPECT_GT(s.roll_rad, 1.0f);  // right side down is roll +
  EXPECT_LT(s.upright, 0.1f);
}

TEST(FreenoveModel, UltrasonicSeesTheWallAheadAndNothingBehind) {
  MujocoBody body = freenove_in("wall.xml");
  Sensors s;
  body.read(s);
  // Wall face at x 0.7, sensor at about x 0.091.
  EXPECT_NEAR(s.range_m, 0.7f - 0.091f, 0.02f);
  body.reset(0.0f, 0.0f, 3.14159f);
  body.read(s);
  EXPECT_FLOAT_EQ(s.range_m, kRangeMaxM);
}

TEST(FreenoveModel, ProgressCountsDisplacementAlongTheHeading) {
  MujocoBody body = freenove_in("flat.xml");
  body.reset(0.0f, 0.0f, 1.5708f);  // facing +y
  mjData* d = body.world().data();
  d->qvel[1] = 0.2;  // moving along +y, i.e. forward
  body.step();
  Sensors s;
  body.read(s);
  EXPECT_GT(s.forward_progress_m, 0.0005f);
  EXPECT_NEAR(s.yaw_rad, 1.5708f, 0.01f);
}

// Walking straight with no steering for 20 s, the measured unit's profile (-1.5 deg/s)
// turns the robot clockwise at about its rate; without the profile it keeps its heading.
TEST(FreenoveModel, YawDriftProfileTurnsAWalkingRobotAtAboutItsRate) {
  DriftProfile drift;
  drift.enabled = true;
  drift.yaw_rate_deg_per_s = -1.5f;
  drift.yaw_noise_std_deg_per_s = 0.5f;
  drift.yaw_max_rate_deg_per_s = 2.0f;
  auto walk = [](MujocoBody& body) {
    SpinalCpg cpg;
    CpgDrive drive;
    MotorCommand command;
    for (int i = 0; i < 4000; ++i) {
      cpg.step(drive, 0.005f, command.u);
      for (float& u : command.u) u *= 0.5f;  // the gait at the gate's mid weight
      body.apply(command);
      body.step();
    }
    return body.yaw() * 57.2958f / 20.0f;  // deg/s
  };
  MujocoBody drifting = freenove_in("flat.xml");
  drifting.set_drift(drift, 1);
  MujocoBody steady = freenove_in("flat.xml");
  const float drift_rate = walk(drifting);
  const float steady_rate = walk(steady);
  EXPECT_LT(drift_rate, -0.5f);
  EXPECT_GT(drift_rate, -4.5f);
  EXPECT_LT(std::abs(steady_rate), 0.3f);
}

TEST(World, MissingOrMalformedFilesAreOneLineErrorsNamingTheFile) {
  const auto scene = models() / "scenes" / "flat.xml";
  try {
    World::load("/no/such/body.xml", scene);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/body.xml"), std::string::npos);
  }
  const std::filesystem::path broken = std::filesystem::path(FLOCKE_TEST_TMP) / "broken.xml";
  std::ofstream(broken) << "<mujoco><worldbody><body><geom type='sphere'</worldbody></mujoco>";
  try {
    World::load(broken, scene);
    FAIL();
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("broken.xml"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(World, BodyWithoutTheNamedJointsIsRefusedNamingTheJoint) {
  const std::filesystem::path other = std::filesystem::path(FLOCKE_TEST_TMP) / "no_legs.xml";
  std::ofstream(other) << "<mujoco><worldbody><body name='base'><freejoint name='root'/>"
                          "<geom type='sphere' size='0.1'/></body></worldbody></mujoco>";
  try {
    MujocoBody body(World::load(other, models() / "scenes" / "flat.xml"), freenove_description());
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("FL_yaw"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace flocke

namespace flocke {
namespace {

MujocoBody go2_in(const char* scene) {
  const BodyDescription d = go2_description();
  return MujocoBody(World::load(models() / d.file, models() / "scenes" / scene), d);
}

TEST(Go2Model, PrimitiveStandInHasThePublishedMassAndNoMeshes) {
  MujocoBody body = go2_in("flat.xml");
  const mjModel* m = body.world().model();
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_NEAR(mass, 15.21, 0.1);
  EXPECT_EQ(m->nmesh, 0);
}

TEST(Go2Model, StandsUnderThePdLayer) {
  MujocoBody body = go2_in("flat.xml");
  settle(body, 600);
  Sensors s;
  body.read(s);
  EXPECT_FALSE(s.fallen);
  EXPECT_GT(s.upright, 0.95f);
  EXPECT_NEAR(body.height(), 0.26, 0.03);
  EXPECT_EQ(body.feet_in_contact(), 4);
  // Near home, anatomically 0: the PD layer sags a little under 15 kg (kp 60 / 80).
  for (float q : s.joint_angle_rad) EXPECT_LT(std::abs(q), 0.15f);
}

TEST(Go2Model, AnatomicalCommandsMoveTheFeetTheRightWay) {
  MujocoBody body = go2_in("flat.xml");
  const auto fl0 = in_base_frame(body, "FL_foot");
  const auto fr0 = in_base_frame(body, "FR_foot");
  const mjModel* m = body.world().model();
  mjData* d = body.world().data();
  const BodyDescription desc = go2_description();
  auto set = [&](int j, float anatomical) {
    d->qpos[m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, desc.joints[j].c_str())]] =
        desc.joint_home[j] + desc.joint_sign[j] * anatomical;
  };
  set(joint_index(kFrontLeft, kPitch), 0.3f);
  set(joint_index(kFrontLeft, kYaw), 0.2f);
  set(joint_index(kFrontRight, kYaw), 0.2f);
  mj_forward(m, d);
  EXPECT_GT(in_base_frame(body, "FL_foot")[0], fl0[0] + 0.02);  // swung forward
  EXPECT_GT(in_base_frame(body, "FL_foot")[1], fl0[1] + 0.02);  // outward, left
  EXPECT_LT(in_base_frame(body, "FR_foot")[1], fr0[1] - 0.02);  // outward, right
  set(joint_index(kFrontLeft, kPitch), 0.0f);
  set(joint_index(kFrontLeft, kKnee), 0.3f);  // more flexion lifts the foot
  mj_forward(m, d);
  EXPECT_GT(in_base_frame(body, "FL_foot")[2], fl0[2] + 0.02);
}

}  // namespace
}  // namespace flocke

namespace flocke {
namespace {

TEST(FreenoveModel, ResetPutsBackTheWholeRobotAndLeavesTheBallWhereItIs) {
  const BodyDescription d = freenove_description();
  MujocoBody body(World::load(models() / d.file, models() / "scenes" / "ball.xml"), d);
  const mjModel* m = body.world().model();
  mjData* data = body.world().data();
  const int ball = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "ball")];
  data->qpos[ball] = 2.5;  // the ball rolled away
  data->qpos[ball + 1] = -1.0;
  data->qpos[0] = 1.0;  // and the robot walked
  const int head = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "head_pan")];
  data->qpos[head] = 0.7;  // its head knocked aside
  body.reset(0.5f, 0.2f, 0.0f);
  EXPECT_DOUBLE_EQ(data->qpos[head], 0.0);
  EXPECT_DOUBLE_EQ(data->qpos[ball], 2.5);
  EXPECT_DOUBLE_EQ(data->qpos[ball + 1], -1.0);
  EXPECT_FLOAT_EQ(body.x(), 0.5f);
  EXPECT_FLOAT_EQ(body.y(), 0.2f);
}

// The ball's margin and equal gap (scenes/ball.xml): MuJoCo reports how far the ball is
// from the robot, within half a metre, as contacts that push nothing.
class BallProximity : public ::testing::Test {
 protected:
  BallProximity() : body_(freenove_in("ball.xml")) {
    const mjModel* m = body_.world().model();
    ball_qpos_ = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "ball")];
    ball_geom_ = mj_name2id(m, mjOBJ_GEOM, "ball");
    body_.reset();
    settle(body_, 200);
  }
  // The ball at rest at (x, 0) on the floor; the contacts as MuJoCo finds them there.
  MujocoBody::Proximity ball_at(double x) {
    mjData* d = body_.world().data();
    d->qpos[ball_qpos_] = x;
    d->qpos[ball_qpos_ + 1] = 0.0;
    d->qpos[ball_qpos_ + 2] = 0.1;
    mj_forward(body_.world().model(), d);
    return body_.proximity_to(ball_geom_);
  }
  MujocoBody body_;
  int ball_qpos_ = 0, ball_geom_ = 0;
};

TEST_F(BallProximity, AFarBallIsBeyondTheMarginAndANearOneReportsItsGap) {
  const auto far = ball_at(2.0);
  EXPECT_FALSE(far.touching);
  EXPECT_TRUE(std::isinf(far.nearest_gap_m));
  // Rolled towards the robot a millimetre at a time: the gap closes a millimetre a step
  // until the first touch.
  double previous_gap = ball_at(0.6).nearest_gap_m;
  ASSERT_TRUE(std::isfinite(previous_gap));
  double x = 0.599;
  for (; x > 0.0 && !ball_at(x).touching; x -= 0.001) {
    const double gap = ball_at(x).nearest_gap_m;
    EXPECT_NEAR(previous_gap - gap, 0.001, 0.0005) << x;  // head-on: the surfaces close 1:1
    previous_gap = gap;
  }
  EXPECT_GT(x, 0.1);  // it met the robot's front, not its centre
  EXPECT_LT(previous_gap, 0.002);
  EXPECT_LE(ball_at(x).nearest_gap_m, 0.0);
}

TEST_F(BallProximity, ABallInsideTheMarginIsNotPushed) {
  double x = 0.6;
  while (ball_at(x).nearest_gap_m > 0.01) x -= 0.001;  // 1 cm from the robot
  mjData* d = body_.world().data();
  settle(body_, 400);  // 2 s standing beside it
  EXPECT_NEAR(d->qpos[ball_qpos_], x, 1e-4);
  EXPECT_NEAR(d->qpos[ball_qpos_ + 1], 0.0, 1e-4);
}

}  // namespace
}  // namespace flocke
