// A reading that is not a finite number never enters the brain: it is a dropout (the last
// finite reading of that field), counted in the report, and the brain goes on exactly as
// if the sensor had dropped out, and still saves and loads.
#include "core/sensor_guard.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/brain.h"
#include "core/brain_state.h"
#include "scripted_sensors.h"

namespace flocke {
namespace {

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Every float reading of Sensors, by name (written here, not taken from the guard).
struct Reading {
  std::string name;
  float& (*of)(Sensors&);
  bool nan_means_unknown = false;
};
std::vector<Reading> every_reading() {
  std::vector<Reading> r;
#define FLOCKE_READING(field, unknown) \
  r.push_back({#field, [](Sensors& s) -> float& { return s.field; }, unknown})
  FLOCKE_READING(pitch_rad, false);
  FLOCKE_READING(roll_rad, false);
  FLOCKE_READING(yaw_rad, false);
  FLOCKE_READING(gyro_x_rad_s, false);
  FLOCKE_READING(gyro_y_rad_s, false);
  FLOCKE_READING(gyro_z_rad_s, false);
  FLOCKE_READING(upright, false);
  FLOCKE_READING(height_m, true);
  FLOCKE_READING(forward_velocity_m_s, true);
  FLOCKE_READING(lateral_velocity_m_s, true);
  FLOCKE_READING(forward_progress_m, false);
  FLOCKE_READING(range_m, false);
  FLOCKE_READING(light_brightness, false);
  FLOCKE_READING(light_heading, false);
  FLOCKE_READING(ball_distance_m, false);
  FLOCKE_READING(ball_heading, false);
  FLOCKE_READING(dt_s, false);
#undef FLOCKE_READING
  static_assert(kMotorCount == 12);
#define FLOCKE_JOINT(array, j) \
  r.push_back({#array "[" #j "]", [](Sensors& s) -> float& { return s.array[j]; }, false})
#define FLOCKE_JOINTS(array) \
  FLOCKE_JOINT(array, 0);    \
  FLOCKE_JOINT(array, 1);    \
  FLOCKE_JOINT(array, 2);    \
  FLOCKE_JOINT(array, 3);    \
  FLOCKE_JOINT(array, 4);    \
  FLOCKE_JOINT(array, 5);    \
  FLOCKE_JOINT(array, 6);    \
  FLOCKE_JOINT(array, 7);    \
  FLOCKE_JOINT(array, 8);    \
  FLOCKE_JOINT(array, 9);    \
  FLOCKE_JOINT(array, 10);   \
  FLOCKE_JOINT(array, 11)
  FLOCKE_JOINTS(joint_angle_rad);
  FLOCKE_JOINTS(joint_velocity_rad_s);
#undef FLOCKE_JOINTS
#undef FLOCKE_JOINT
  return r;
}

Sensors reading_set(float value) {
  Sensors s;
  s.dt_s = 0.02f;
  s.upright = 0.9f;
  s.range_m = 1.5f;
  s.pitch_rad = value;
  return s;
}

TEST(SensorGuard, ANonFiniteReadingIsTheLastFiniteOneAndIsCounted) {
  for (const Reading& reading : every_reading()) {
    if (reading.nan_means_unknown) continue;
    for (float bad : {kNan, kInf, -kInf}) {
      SensorGuard guard;
      Sensors good = reading_set(0.1f), out;
      reading.of(good) = reading.name == "dt_s" ? 0.015f : 0.25f;
      EXPECT_EQ(guard.admit(good, out), 0) << reading.name;
      Sensors broken = good;
      reading.of(broken) = bad;
      EXPECT_EQ(guard.admit(broken, out), 1) << reading.name;
      EXPECT_EQ(reading.of(out), reading.of(good)) << reading.name;
    }
  }
}

TEST(SensorGuard, BeforeAnyFiniteReadingTheRestingValueStandsIn) {
  SensorGuard guard;
  Sensors broken;
  broken.upright = kNan;
  broken.range_m = kNan;
  broken.dt_s = kNan;
  Sensors out;
  EXPECT_EQ(guard.admit(broken, out), 3);
  const Sensors rest;
  EXPECT_EQ(out.upright, rest.upright);
  EXPECT_EQ(out.range_m, rest.range_m);
  EXPECT_EQ(out.dt_s, rest.dt_s);
}

// NaN already says "unknown" for height and velocities (hardware measures none); an
// infinity there becomes unknown and is counted.
TEST(SensorGuard, UnknownReadingsStayUnknownAndInfinitiesBecomeUnknown) {
  for (const Reading& reading : every_reading()) {
    if (!reading.nan_means_unknown) continue;
    SensorGuard guard;
    Sensors s = reading_set(0.0f), out;
    reading.of(s) = kNan;
    EXPECT_EQ(guard.admit(s, out), 0) << reading.name;
    EXPECT_TRUE(std::isnan(reading.of(out))) << reading.name;
    reading.of(s) = -kInf;
    EXPECT_EQ(guard.admit(s, out), 1) << reading.name;
    EXPECT_TRUE(std::isnan(reading.of(out))) << reading.name;
  }
}

TEST(SensorGuard, AControlPeriodOutsideZeroToOneSecondIsMissing) {
  SensorGuard guard;
  Sensors s = reading_set(0.0f), out;
  guard.admit(s, out);
  for (float bad : {0.0f, -0.02f, 5.0f}) {
    s.dt_s = bad;
    EXPECT_EQ(guard.admit(s, out), 1) << bad;
    EXPECT_EQ(out.dt_s, 0.02f) << bad;
  }
  s.dt_s = 1.0f;
  EXPECT_EQ(guard.admit(s, out), 0);
}

// For every reading and each of NaN, +inf and -inf at step 300: the 200 steps that follow
// give exactly the commands of a run whose sensor dropped out there (the last finite
// reading again, or unknown), the report counts the one reading, and the brain's state
// saves and restores.
TEST(SensorGuard, ABrainFedNonFiniteReadingsGoesOnAsThroughADropout) {
  constexpr int kBad = 300, kAfter = 200;
  // The commands from step kBad on, with `at_bad` as the readings of step kBad.
  const auto commands_of = [](const Sensors& at_bad, int missing, Brain& brain) {
    testing::ScriptedSensors stream(7);
    std::vector<MotorCommand> out;
    MotorCommand command;
    for (int i = 0; i <= kBad + kAfter; ++i) {
      brain.step(i == kBad ? at_bad : stream.at(i), command);
      EXPECT_EQ(brain.report().missing_readings, i == kBad ? missing : 0);
      if (i >= kBad) out.push_back(command);
      stream.apply(command);
    }
    return out;
  };
  // The stream's sensors at steps kBad - 1 and kBad (the body depends on the commands,
  // which are the same in every run up to kBad).
  Sensors before, at_bad;
  {
    Brain brain(BrainConfig{});
    testing::ScriptedSensors stream(7);
    MotorCommand command;
    for (int i = 0; i <= kBad; ++i) {
      const Sensors s = stream.at(i);
      if (i == kBad - 1) before = s;
      if (i == kBad) at_bad = s;
      brain.step(s, command);
      stream.apply(command);
    }
  }
  int cases = 0;
  for (const Reading& reading : every_reading()) {
    for (float bad : {kNan, kInf, -kInf}) {
      if (reading.nan_means_unknown && std::isnan(bad)) continue;  // NaN is "unknown" there
      Sensors broken = at_bad, dropout = at_bad;
      reading.of(broken) = bad;
      reading.of(dropout) = reading.nan_means_unknown ? kNan : reading.of(before);
      Brain a(BrainConfig{}), b(BrainConfig{});
      const auto with_bad = commands_of(broken, 1, a);
      const auto with_dropout = commands_of(dropout, 0, b);
      ASSERT_EQ(with_bad.size(), with_dropout.size());
      for (std::size_t k = 0; k < with_bad.size(); ++k) {
        ASSERT_EQ(with_bad[k].u, with_dropout[k].u)
            << reading.name << " = " << bad << ", step " << kBad + static_cast<int>(k);
      }
      const proto::BrainState saved = save_brain_state(a);
      EXPECT_NO_THROW(check_brain_state(saved)) << reading.name << " = " << bad;
      EXPECT_NO_THROW(restore_brain(saved, BrainConfig{})) << reading.name << " = " << bad;
      ++cases;
    }
  }
  EXPECT_EQ(cases, 41 * 3 - 3);
}

// A dropout after a restore holds what the saved brain last read, as if never stopped.
TEST(SensorGuard, TheLastReadingsAreBrainStateSoARestoredBrainHoldsTheSame) {
  Brain brain(BrainConfig{});
  testing::ScriptedSensors stream(3);
  MotorCommand command;
  for (int i = 0; i < 400; ++i) {
    brain.step(stream.at(i), command);
    stream.apply(command);
  }
  Brain restored = restore_brain(save_brain_state(brain), BrainConfig{});
  Sensors broken = stream.at(400);
  broken.pitch_rad = kNan;
  broken.dt_s = kInf;
  MotorCommand a, b;
  brain.step(broken, a);
  restored.step(broken, b);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(restored.report().missing_readings, 2);
}

}  // namespace
}  // namespace flocke
