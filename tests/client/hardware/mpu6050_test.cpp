// The MPU6050 driver and the attitude fusion against a register-level model of the chip.
#include "client/hardware/mpu6050.h"

#include <gtest/gtest.h>

#include <numbers>

#include "client/hardware/imu_fusion.h"
#include "device_models.h"

namespace flocke::hardware {
namespace {

using testing::FakeI2cBus;
using testing::Mpu6050Model;

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

void no_sleep(std::chrono::microseconds) {}

struct ImuRig {
  FakeI2cBus bus;
  Mpu6050Model chip;
  Mpu6050 imu{bus};
  ImuRig() { bus.attach(0x68, chip); }
};

TEST(Mpu6050, SetUpWakesTheChipAndSetsBothRanges) {
  ImuRig rig;
  EXPECT_EQ(rig.imu.read_raw().accel_g[2], 0.0f);  // asleep: the data registers read 0
  EXPECT_EQ(rig.imu.set_up(no_sleep), 0x68);
  // Reset, awake on the gyro's PLL, 44 Hz low-pass, 200 Hz sampling, +-2 g, +-250 deg/s.
  const std::vector<std::vector<std::uint8_t>> expected{{0x6B, 0x80}, {0x6B, 0x01}, {0x1A, 0x03},
                                                        {0x19, 0x04}, {0x1C, 0x00}, {0x1B, 0x00}};
  ASSERT_EQ(rig.bus.writes.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(rig.bus.writes[i].bytes, expected[i]);
  EXPECT_EQ(rig.chip.resets, 1);
  EXPECT_TRUE(rig.chip.low_pass_on());
  const ImuSample level = rig.imu.read_raw();
  EXPECT_NEAR(level.accel_g[0], 0.0, 1e-3);
  EXPECT_NEAR(level.accel_g[2], 1.0, 1e-3);
}

TEST(Mpu6050, ScalesMatchTheConfiguredRanges) {
  ImuRig rig;
  rig.imu.set_up(no_sleep);
  rig.chip.pitch_rad = 30.0 * kRadPerDeg;
  rig.chip.rate_deg_s = {100.0, -200.0, 12.5};
  const ImuSample s = rig.imu.read_raw();
  EXPECT_NEAR(s.accel_g[0], -0.5, 1e-3);
  EXPECT_NEAR(s.accel_g[2], std::cos(30.0 * kRadPerDeg), 1e-3);
  EXPECT_NEAR(s.gyro_deg_s[0], 100.0, 0.01);
  EXPECT_NEAR(s.gyro_deg_s[1], -200.0, 0.01);
  EXPECT_NEAR(s.gyro_deg_s[2], 12.5, 0.01);
}

TEST(Mpu6050, GyroBiasComesFromStillSamples) {
  ImuRig rig;
  rig.imu.set_up(no_sleep);
  rig.chip.gyro_bias_deg_s = {1.5, -2.0, 0.7};
  rig.imu.calibrate_gyro(no_sleep);
  EXPECT_NEAR(rig.imu.gyro_bias_deg_s()[0], 1.5, 0.01);
  EXPECT_NEAR(rig.imu.gyro_bias_deg_s()[1], -2.0, 0.01);
  const ImuSample still = rig.imu.read();
  for (float g : still.gyro_deg_s) EXPECT_NEAR(g, 0.0, 0.01);
}

// Feeds the model a rotation at `rate_deg_s` about one axis for `seconds`, then holds, and
// returns the worst error of the fused angle during the hold.
struct RotationResult {
  double worst_while_moving_deg = 0, worst_while_holding_deg = 0, final_deg = 0;
};
RotationResult rotate(int axis, double rate_deg_s, double seconds, double hold_seconds) {
  ImuRig rig;
  rig.imu.set_up(no_sleep);
  rig.chip.gyro_bias_deg_s = {0.8, -0.4, 0.3};
  rig.imu.calibrate_gyro(no_sleep);
  ImuFusion fusion;
  const double dt = 0.02;  // the 50 Hz loop
  // At rest first, as the backend's warm-up: the Kalman filters start from still readings,
  // so their lag at the start of a turn cancels their tail at its end.
  for (int i = 0; i < 50; ++i) fusion.update(rig.imu.read(), static_cast<float>(dt));
  double truth_deg = 0;
  RotationResult r;
  const int moving = static_cast<int>(seconds / dt), holding = static_cast<int>(hold_seconds / dt);
  for (int i = 0; i < moving + holding; ++i) {
    const bool move = i < moving;
    if (move) truth_deg += rate_deg_s * dt;
    rig.chip.rate_deg_s = {0, 0, 0};
    rig.chip.rate_deg_s[axis] = move ? rate_deg_s : 0.0;
    (axis == 0   ? rig.chip.roll_rad
     : axis == 1 ? rig.chip.pitch_rad
                 : rig.chip.yaw_rad) = truth_deg * kRadPerDeg;
    fusion.update(rig.imu.read(), static_cast<float>(dt));
    const ImuAngles a = fusion.angles();
    const double fused = axis == 0 ? a.roll_deg : axis == 1 ? a.pitch_deg : a.yaw_deg;
    const double error = std::abs(fused - truth_deg);
    (move ? r.worst_while_moving_deg : r.worst_while_holding_deg) =
        std::max(move ? r.worst_while_moving_deg : r.worst_while_holding_deg,
                 i > moving + holding / 2 || move ? error : 0.0);
    r.final_deg = fused;
  }
  return r;
}

TEST(ImuFusion, FollowsAPitchRotationAndSettlesOnIt) {
  const RotationResult r = rotate(1, 20.0, 1.0, 3.0);  // nose down to 20 degrees
  EXPECT_LT(r.worst_while_moving_deg, 6.0);
  EXPECT_LT(r.worst_while_holding_deg, 0.5);
  EXPECT_NEAR(r.final_deg, 20.0, 0.5);
}

TEST(ImuFusion, FollowsARollRotationBothWays) {
  EXPECT_NEAR(rotate(0, 15.0, 1.0, 3.0).final_deg, 15.0, 0.5);
  EXPECT_NEAR(rotate(0, -25.0, 1.0, 3.0).final_deg, -25.0, 0.5);
}

TEST(ImuFusion, YawIntegratesTheGyroInTheRightUnits) {
  // 45 deg/s for 2 s is 90 degrees; gravity says nothing about yaw, so this is the gyro
  // alone (integrated unconverted, as the kit's deg/s, it would be 57 times too far).
  const RotationResult r = rotate(2, 45.0, 2.0, 1.0);
  EXPECT_NEAR(r.final_deg, 90.0, 3.0);
}

TEST(ImuFusion, GarbageSamplesDoNotBreakTheAttitude) {
  ImuFusion fusion;
  ImuSample level;
  level.accel_g = {0, 0, 1};
  for (int i = 0; i < 10; ++i) fusion.update(level, 0.02f);
  ImuSample bad;
  bad.accel_g = {std::nanf(""), INFINITY, 0};
  bad.gyro_deg_s = {std::nanf(""), 0, -INFINITY};
  for (int i = 0; i < 10; ++i) fusion.update(bad, 0.02f);
  fusion.update(level, std::nanf(""));
  const ImuAngles a = fusion.angles();
  EXPECT_TRUE(std::isfinite(a.pitch_deg) && std::isfinite(a.roll_deg) && std::isfinite(a.yaw_deg));
  EXPECT_NEAR(a.pitch_deg, 0.0, 1.0);
}

}  // namespace
}  // namespace flocke::hardware
