// The hardware backend over models of the kit's devices: what reaches the servos, what the
// brain reads from the IMU and sonar, and the emergency stop's writes.
#include "client/robot/hardware_backend.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <thread>

#include "client/hardware/freenove_servos.h"
#include "device_models.h"

namespace flocke::robot {
namespace {

using hardware::testing::FakeI2cBus;
using hardware::testing::HcSr04Model;
using hardware::testing::Mpu6050Model;
using hardware::testing::Pca9685Model;

constexpr double kTickUs = 122.0 / 25.0;  // one PCA9685 tick at 50 Hz
// The kit truncates the pulse to whole ticks and counts 4096 of them in 20 ms (the chip's
// are 19.99 ms): up to 1.5 ticks, 0.66 degrees, off the ideal angle.
constexpr double kServoResolutionDeg = 1.5 * kTickUs * 180.0 / 2000.0;

double servo_deg_of_pulse(double pulse_us) { return (pulse_us - 500.0) / 2000.0 * 180.0; }

// The emergency stop as the servos see it: 1.5 ms (90 degrees) on channels 2-13.
void expect_every_leg_servo_neutral(const Pca9685Model& servos) {
  for (int channel = 2; channel <= 13; ++channel)
    EXPECT_NEAR(servos.pulse_us(channel), 1500.0, kTickUs) << "channel " << channel;
}

MotorCommand every_joint(float u) {
  MotorCommand c;
  c.u.fill(u);
  return c;
}

struct Rig {
  Pca9685Model servos;
  Mpu6050Model imu;
  FakeI2cBus* bus = nullptr;
  std::vector<std::string> log;
  StopFlag stop{0};
  std::chrono::steady_clock::time_point now{};  // advanced 10 ms by each read and write

  std::unique_ptr<RobotBackend> open(bool with_imu = true, HardwareOptions options = {},
                                     std::unique_ptr<hardware::SonarPins> sonar = nullptr) {
    auto owned = std::make_unique<FakeI2cBus>();
    bus = owned.get();
    bus->attach(0x40, servos);
    if (with_imu) bus->attach(0x68, imu);
    options.emergency_stop_asked = [this] { return stop.load() != 0; };
    options.sleep = [](std::chrono::microseconds) {};
    options.clock = [this] { return now += std::chrono::milliseconds(10); };  // 20 ms a step
    options.log = [this](const std::string& line) { log.push_back(line); };
    return make_hardware_backend(std::move(owned), std::move(sonar), options);
  }
};

TEST(HardwareBackend, TheStandCommandReachesTheServosAsTheKitsIkSaysAt50Hz) {
  Rig rig;
  auto backend = rig.open();
  EXPECT_NEAR(rig.servos.pwm_hz(), 50.0, 0.1);
  backend->write(MotorCommand{});
  // The kit's stand (foot at x 10, y 99, z +-10 mm) by the kit's formulas, worked by hand:
  // left legs (a, 90 - b, c) = (84, 128, 91), right legs (a, 90 + b, 180 - c) = (96, 52,
  // 89), on channels FL 4/3/2, RL 7/6/5, RR 8/9/10, FR 11/12/13.
  const std::map<int, double> stand_deg{{4, 84}, {3, 128}, {2, 91},  {7, 84},  {6, 128}, {5, 91},
                                        {8, 96}, {9, 52},  {10, 89}, {11, 96}, {12, 52}, {13, 89}};
  for (const auto& [channel, deg] : stand_deg) {
    EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(channel)), deg, kServoResolutionDeg)
        << "channel " << channel;
  }
  EXPECT_EQ(rig.servos.off_ticks(0), 0);  // channels 0, 1, 14, 15 carry no leg servo
  EXPECT_EQ(rig.servos.off_ticks(15), 0);
}

TEST(HardwareBackend, AForwardPitchCommandMovesTheLeftAndRightThighServosOppositeWays) {
  Rig rig;
  auto backend = rig.open();
  backend->write(MotorCommand{});
  const double fl_stand = rig.servos.pulse_us(3), fr_stand = rig.servos.pulse_us(12);
  MotorCommand forward;
  forward.u[joint_index(kFrontLeft, kPitch)] = 0.1f;
  forward.u[joint_index(kFrontRight, kPitch)] = 0.1f;
  backend->write(forward);
  // 0.1 * 70 degrees = 7 degrees of thigh; mirrored servos: left 90 - b, right 90 + b.
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(3)) - servo_deg_of_pulse(fl_stand), -7.0, 0.2);
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(12)) - servo_deg_of_pulse(fr_stand), 7.0, 0.2);
  // What the brain reads back as the joint angle (no encoders: the command it gave).
  Sensors s;
  backend->read(1, s);
  EXPECT_NEAR(s.joint_angle_rad[joint_index(kFrontLeft, kPitch)], 0.1 * 1.2217, 1e-4);
}

TEST(HardwareBackend, EveryServoStaysWithinTheKitsLimitsWhateverTheCommand) {
  Rig rig;
  auto backend = rig.open();
  for (float u : {-1.0f, 1.0f, 1e9f, -1e9f, std::nanf("")}) {
    MotorCommand c;
    c.u.fill(u);
    backend->write(c);
    for (int channel = 2; channel <= 13; ++channel) {
      const double deg = servo_deg_of_pulse(rig.servos.pulse_us(channel));
      EXPECT_GE(deg, 18.0 - 0.5) << "u " << u << " channel " << channel;
      EXPECT_LE(deg, 162.0 + 0.5) << "u " << u << " channel " << channel;
    }
  }
}

TEST(HardwareBackend, AStopWritesTheEmergencyStopAndHoldsItThroughStand) {
  Rig rig;
  auto backend = rig.open();
  const MotorCommand c = every_joint(0.3f);
  backend->write(c);
  rig.stop = 1;  // SIGINT
  rig.bus->writes.clear();
  backend->write(c);
  backend->stand();
  // Exactly one write: the twelve leg channels (LED2 on) to neutral 90 degrees (1.5 ms).
  ASSERT_EQ(rig.bus->writes.size(), 1u);
  EXPECT_EQ(rig.bus->writes[0].bytes[0], 0x06 + 4 * 2);
  EXPECT_EQ(rig.bus->writes[0].bytes.size(), 49u);
  expect_every_leg_servo_neutral(rig.servos);
  ASSERT_FALSE(rig.log.empty());
  EXPECT_NE(rig.log.back().find("emergency stop"), std::string::npos);
}

TEST(HardwareBackend, AStopAfterTheLastWriteStillEndsInTheEmergencyStop) {
  Rig rig;
  auto backend = rig.open();
  const MotorCommand c = every_joint(0.3f);
  backend->write(c);
  rig.stop = 1;  // the signal came after this step's write
  backend->stand();
  expect_every_leg_servo_neutral(rig.servos);
}

TEST(HardwareBackend, WithoutAStopTheSessionEndsInTheStandPose) {
  Rig rig;
  auto backend = rig.open();
  const MotorCommand c = every_joint(0.3f);
  backend->write(c);
  backend->stand();
  const FreenoveIk ik;
  const auto fl = FreenoveIk::servo_angles_deg(kFrontLeft, ik.stand_angles(kFrontLeft));
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(3)), fl[kPitch], kServoResolutionDeg);
}

TEST(HardwareBackend, ABadlyMissedDeadlineStopsTheServosAndEndsTheSession) {
  Rig rig;
  HardwareOptions options;
  options.deadline_late = std::chrono::milliseconds(30);
  auto backend = rig.open(true, options);
  backend->write(MotorCommand{});
  backend->write(MotorCommand{});
  rig.now += std::chrono::milliseconds(60);  // 20 ms period + 50 late
  EXPECT_THROW(backend->write(MotorCommand{}), Error);
  expect_every_leg_servo_neutral(rig.servos);
}

TEST(HardwareBackend, ASlowRateIsNotALateLoop) {
  Rig rig;
  HardwareOptions options;
  options.rate_hz = 10.0;  // a 100 ms period
  options.deadline_late = std::chrono::milliseconds(30);
  auto backend = rig.open(true, options);
  backend->write(MotorCommand{});
  rig.now += std::chrono::milliseconds(100);  // 110 ms after the last: 10 ms late
  EXPECT_NO_THROW(backend->write(MotorCommand{}));
}

TEST(HardwareBackend, TheRobotRefusesToRunAsFastAsPossible) {
  Rig rig;
  HardwareOptions options;
  options.rate_hz = 0.0;
  EXPECT_THROW(rig.open(true, options), Error);
  options.dry_run = true;  // a dry run may
  EXPECT_NO_THROW(rig.open(true, options));
}

TEST(HardwareBackend, ASessionLeftAfterASignalWithoutStandStillEndsInTheEmergencyStop) {
  Rig rig;
  {
    auto backend = rig.open();
    const MotorCommand c = every_joint(0.3f);
    backend->write(c);
    rig.stop = 2;  // a second Ctrl-C: the session skips stand
  }
  expect_every_leg_servo_neutral(rig.servos);
}

TEST(HardwareBackend, TheImuIntegratesTheMeasuredStepNotTheNominalOne) {
  // Reads 40 ms apart on a 50 Hz loop: 2 s of a 45 deg/s turn must read 90 degrees of yaw
  // (the nominal 20 ms would make it 45).
  Rig rig;
  auto backend = rig.open();
  Sensors s;
  backend->read(0, s);  // the first step has no measured length: the nominal one
  EXPECT_NEAR(s.dt_s, 0.02, 1e-4);
  rig.imu.rate_deg_s = {0, 0, 45.0};
  double yaw_deg = 0;
  for (int i = 0; i < 50; ++i) {
    rig.now += std::chrono::milliseconds(30);  // + the read's own 10 ms
    yaw_deg += 45.0 * 0.04;
    rig.imu.yaw_rad = yaw_deg * std::numbers::pi / 180.0;
    backend->read(i, s);
    EXPECT_NEAR(s.dt_s, 0.04, 1e-4);
  }
  rig.imu.rate_deg_s = {0, 0, 0};
  for (int i = 0; i < 25; ++i) {  // the filters settle, still at 40 ms
    rig.now += std::chrono::milliseconds(30);
    backend->read(50 + i, s);
  }
  EXPECT_NEAR(s.yaw_rad * 180.0 / std::numbers::pi, 90.0, 4.0);
}

TEST(HardwareBackend, ImuAxesMapAChipTurnedOnTheBoard) {
  EXPECT_THROW(parse_imu_axes("x,x,z"), Error);
  EXPECT_THROW(parse_imu_axes("x,y"), Error);
  EXPECT_THROW(parse_imu_axes("x,y,w"), Error);
  EXPECT_THROW(parse_imu_axes("x,y,z,"), Error);
  EXPECT_THROW(parse_imu_axes("--x,y,z"), Error);
  // A chip whose x points to the body's right (-y) and y forward: "y,-x,z".
  Rig rig;
  rig.imu.pitch_rad = 20.0 * std::numbers::pi / 180.0;  // the chip tips about its own y
  HardwareOptions options;
  options.imu_axes = "y,-x,z";
  auto backend = rig.open(true, options);
  Sensors s;
  for (int i = 0; i < 50; ++i) backend->read(i, s);
  // The chip's y is the body's x: a tip about it is the body's roll, right side down.
  EXPECT_NEAR(s.roll_rad, 20.0 * std::numbers::pi / 180.0, 0.01);
  EXPECT_NEAR(s.pitch_rad, 0.0, 0.01);
}

TEST(HardwareBackend, TheEmergencyStopKeepsEachServosCalibration) {
  const auto path = std::filesystem::temp_directory_path() / "flocke-calibration-test.txt";
  std::ofstream(path) << "# channel offset\n4 -3.5\n12 6  # right front thigh\n\n";
  Rig rig;
  HardwareOptions options;
  options.calibration_file = path.string();
  auto backend = rig.open(true, options);
  rig.stop = 1;
  backend->write(MotorCommand{});
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(4)), 86.5, 0.5);
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(12)), 96.0, 0.5);
  EXPECT_NEAR(servo_deg_of_pulse(rig.servos.pulse_us(5)), 90.0, 0.5);
  std::filesystem::remove(path);
}

TEST(HardwareBackend, ABadCalibrationFileIsRefusedWithItsLine) {
  const auto path = std::filesystem::temp_directory_path() / "flocke-bad-calibration.txt";
  for (const char* text : {"4 -3.5\n20 1\n", "4 abc\n", "4 45\n", "4 nan\n", "4 1 2\n"}) {
    std::ofstream(path) << text;
    Rig rig;
    HardwareOptions options;
    options.calibration_file = path.string();
    try {
      rig.open(true, options);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
      EXPECT_NE(std::string(e.what()).find("line"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(path);
}

TEST(HardwareBackend, WithoutTheServoBoardItRefusesToStart) {
  auto bus = std::make_unique<FakeI2cBus>();
  try {
    make_hardware_backend(std::move(bus), nullptr, {});
    ADD_FAILURE() << "started without servos";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kUnavailable);
    EXPECT_NE(std::string(e.what()).find("0x40"), std::string::npos);
  }
}

TEST(HardwareBackend, WithoutAnImuItWarnsAndReportsUpright) {
  Rig rig;
  auto backend = rig.open(false);
  ASSERT_FALSE(rig.log.empty());
  EXPECT_NE(rig.log.front().find("no MPU6050"), std::string::npos);
  Sensors s;
  backend->read(0, s);
  EXPECT_EQ(s.upright, 1.0f);
  EXPECT_FALSE(s.fallen);
  EXPECT_TRUE(std::isnan(s.forward_velocity_m_s));  // never made up
}

TEST(HardwareBackend, TheImuTiltReachesTheBrainInItsConventions) {
  Rig rig;
  rig.imu.pitch_rad = 20.0 * std::numbers::pi / 180.0;  // nose down
  auto backend = rig.open();
  Sensors s;
  for (int i = 0; i < 50; ++i) backend->read(i, s);
  EXPECT_NEAR(s.pitch_rad, 20.0 * std::numbers::pi / 180.0, 0.01);
  EXPECT_NEAR(s.roll_rad, 0.0, 0.01);
  EXPECT_NEAR(s.upright, 1.0 - 20.0 / 45.0, 0.02);
  EXPECT_FALSE(s.fallen);
  rig.imu.pitch_rad = 0;
  rig.imu.roll_rad = 80.0 * std::numbers::pi / 180.0;  // on its side
  for (int i = 0; i < 200; ++i) backend->read(i, s);
  EXPECT_TRUE(s.fallen);
  EXPECT_EQ(s.upright, 0.0f);
}

// An MPU6050 model whose bus transfers fail while `failing` is set.
class FlakyImu : public Mpu6050Model {
 public:
  bool failing = false;
  void read(std::span<std::uint8_t> out) override {
    if (failing) throw Error(ErrorKind::kUnavailable, "I2C transfer to 0x68 failed");
    Mpu6050Model::read(out);
  }
};

TEST(HardwareBackend, AnImuGlitchIsAMissingReadingAndALostImuEndsTheSession) {
  Rig rig;
  FlakyImu flaky;
  auto owned = std::make_unique<FakeI2cBus>();
  owned->attach(0x40, rig.servos);
  owned->attach(0x68, flaky);
  HardwareOptions options;
  options.sleep = [](std::chrono::microseconds) {};
  auto backend = make_hardware_backend(std::move(owned), nullptr, options);
  Sensors s;
  flaky.failing = true;
  backend->read(0, s);
  EXPECT_TRUE(std::isnan(s.pitch_rad));  // the brain's sensor guard holds the last reading
  EXPECT_TRUE(std::isnan(s.upright));
  flaky.failing = false;
  backend->read(1, s);
  EXPECT_NEAR(s.upright, 1.0, 1e-3);
  flaky.failing = true;
  EXPECT_THROW(for (int i = 0; i < 60; ++i) backend->read(2 + i, s), Error);
}

TEST(HardwareBackend, TheSonarThreadsMedianReachesTheBrainInMetres) {
  Rig rig;
  auto sonar = std::make_unique<HcSr04Model>();
  sonar->distance_cm = 42.0;
  auto backend = rig.open(true, {}, std::move(sonar));
  Sensors s;
  for (int i = 0; i < 200 && !(s.range_m < 1.0f); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    backend->read(i, s);
  }
  EXPECT_NEAR(s.range_m, 0.42, 0.005);
}

TEST(HardwareBackend, TheSelfTestReportsWhatAnswers) {
  FakeI2cBus bus;
  Pca9685Model servos;
  bus.attach(0x40, servos);
  HcSr04Model sonar;
  sonar.distance_cm = 120.0;
  const HardwareProbe found = probe_hardware(bus, &sonar);
  EXPECT_TRUE(found.servo_board);
  EXPECT_FALSE(found.imu);
  EXPECT_NEAR(found.sonar_cm, 120.0, 0.1);
  EXPECT_NE(found.report.find("MPU6050 IMU: missing"), std::string::npos) << found.report;
  Mpu6050Model imu;
  bus.attach(0x68, imu);
  const HardwareProbe both = probe_hardware(bus, nullptr);
  EXPECT_TRUE(both.imu);
  EXPECT_EQ(both.imu_who_am_i, 0x68);
}

}  // namespace
}  // namespace flocke::robot
