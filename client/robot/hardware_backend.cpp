// The hardware backend: sensors in (IMU fusion, the sonar thread's median), the motor
// command out (Freenove IK -> calibrated servo angles -> one PCA9685 burst).
#include "client/robot/hardware_backend.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "client/hardware/freenove_servos.h"
#include "client/hardware/imu_fusion.h"
#include "client/hardware/mpu6050.h"
#include "client/hardware/pca9685.h"
#include "proto/error.h"

namespace flocke::robot {
namespace {

using namespace flocke::hardware;

constexpr std::uint8_t kServoBoardAddress = 0x40;
constexpr std::uint8_t kImuAddress = 0x68;
constexpr int kFirstLegChannel = 2;
constexpr int kLegChannels = 12;
constexpr int kImuWarmUpUpdates = 50;
constexpr float kFallenCosTilt = 0.3f;  // the sim's fall detector: R_zz < 0.3
// An IMU read that fails (a glitch on the bus) is a missing reading the brain's sensor
// guard holds over; this many in a row is a lost IMU, which ends the session.
constexpr int kImuFailuresInARow = 50;

// A dry run's bus: a servo board that takes every write, nothing else on the bus.
class DryRunBus : public I2cBus {
 public:
  void write(std::uint8_t address, std::span<const std::uint8_t>) override { require(address); }
  void write_read(std::uint8_t address, std::span<const std::uint8_t>,
                  std::span<std::uint8_t> in) override {
    require(address);
    for (auto& b : in) b = 0;
  }
  bool probe(std::uint8_t address) override { return address == kServoBoardAddress; }
  std::string name() const override { return "dry run"; }

 private:
  static void require(std::uint8_t address) {
    if (address != kServoBoardAddress)
      throw Error(ErrorKind::kUnavailable, "no device at that address in a dry run");
  }
};

class HardwareBackend : public RobotBackend {
 public:
  HardwareBackend(std::unique_ptr<I2cBus> bus, std::unique_ptr<SonarPins> sonar,
                  const HardwareOptions& options)
      : options_(options),
        bus_(std::move(bus)),
        servo_map_(options.calibration_file.empty()
                       ? ServoCalibration{}
                       : load_servo_calibration(options.calibration_file)),
        servos_(*bus_),
        axes_(parse_imu_axes(options.imu_axes)),
        nominal_dt_s_(options.rate_hz > 0 ? static_cast<float>(1.0 / options.rate_hz) : 0.02f) {
    if (!(options.rate_hz > 0) && !options.dry_run) {
      throw Error(ErrorKind::kInvalidArgument,
                  "the robot needs a fixed --rate (50 is the kit's); as fast as possible is for "
                  "dry runs and simulation");
    }
    if (!bus_->probe(kServoBoardAddress)) {
      throw Error(ErrorKind::kUnavailable,
                  "no PCA9685 servo board answers at 0x40 on " + bus_->name() +
                      " (check its wiring and power; --dry-run runs without the devices)");
    }
    servos_.set_up();
    if (bus_->probe(kImuAddress)) {
      try {
        imu_ = std::make_unique<Mpu6050>(*bus_);
        const int who = imu_->set_up(options.sleep);
        if (who != kImuAddress)
          say(fmt::format("the IMU answers WHO_AM_I 0x{:02x} (a clone?)", who));
        imu_->calibrate_gyro(options.sleep);
        for (int i = 0; i < kImuWarmUpUpdates; ++i)
          fusion_.update(to_body_axes(axes_, imu_->read()), nominal_dt_s_);
      } catch (const Error& e) {
        imu_.reset();
        say(std::string("the MPU6050 at 0x68 answers but fails (") + e.what() +
            "): running without it, upright taken as 1");
      }
    } else if (!options.dry_run) {
      say("no MPU6050 at 0x68 on " + bus_->name() +
          ": upright is taken as 1 and the brain gets no tilt (check the IMU's wiring)");
    }
    if (sonar) sonar_ = std::make_unique<SonarThread>(std::move(sonar));
  }

  // A session that ends any way after a signal (a second Ctrl-C skips stand, an error
  // unwinds) still leaves the servos at the emergency stop.
  ~HardwareBackend() override {
    if (!emergency_stop_asked()) return;
    try {
      emergency_stop("a stop was asked");
    } catch (const Error&) {
    }
  }

  std::string_view kind() const override { return "hardware"; }

  void read(long, Sensors& s) override {
    s = Sensors{};
    // The step as measured (a late step integrates what really passed), within 1-100 ms;
    // a dry run, as fast as possible, takes the nominal one.
    const auto now = options_.clock();
    float dt = nominal_dt_s_;
    if (!options_.dry_run && last_read_ != std::chrono::steady_clock::time_point{})
      dt = std::clamp(std::chrono::duration<float>(now - last_read_).count(), 0.001f, 0.1f);
    last_read_ = now;
    s.dt_s = dt;
    for (int j = 0; j < kMotorCount; ++j) {
      s.joint_angle_rad[j] = offsets_[j];
      s.joint_velocity_rad_s[j] = (offsets_[j] - previous_offsets_[j]) / dt;
    }
    if (imu_) {
      ImuSample sample;
      try {
        sample = to_body_axes(axes_, imu_->read());
        imu_failures_in_a_row_ = 0;
      } catch (const Error& e) {
        ++imu_failures_;
        if (++imu_failures_in_a_row_ >= kImuFailuresInARow) throw;
        if (imu_failures_in_a_row_ == 1) say(std::string(e.what()) + ": IMU reading missing");
        const float missing = std::numeric_limits<float>::quiet_NaN();
        s.pitch_rad = s.roll_rad = s.yaw_rad = missing;
        s.gyro_x_rad_s = s.gyro_y_rad_s = s.gyro_z_rad_s = s.upright = missing;
        return read_sonar(s);
      }
      fusion_.update(sample, dt);
      const ImuAngles a = fusion_.angles();
      constexpr float kRadPerDeg = std::numbers::pi_v<float> / 180.0f;
      s.pitch_rad = a.pitch_deg * kRadPerDeg;
      s.roll_rad = a.roll_deg * kRadPerDeg;
      s.yaw_rad = a.yaw_deg * kRadPerDeg;
      s.gyro_x_rad_s = sample.gyro_deg_s[0] * kRadPerDeg;
      s.gyro_y_rad_s = sample.gyro_deg_s[1] * kRadPerDeg;
      s.gyro_z_rad_s = sample.gyro_deg_s[2] * kRadPerDeg;
      s.upright = upright_from_tilt(s.pitch_rad, s.roll_rad);
      s.fallen = std::cos(s.pitch_rad) * std::cos(s.roll_rad) < kFallenCosTilt;
    }
    read_sonar(s);
  }

  void write(const MotorCommand& command) override {
    const auto now = options_.clock();
    const auto gap = now - last_write_;
    const bool first = steps_written_ == 0;
    last_write_ = now;
    if (emergency_stop_asked()) {
      emergency_stop("a stop was asked");
      return;
    }
    const auto late = gap - std::chrono::duration<double>(nominal_dt_s_);
    if (!first && !options_.dry_run && late > options_.deadline_late) {
      emergency_stop("the loop missed its deadline");
      throw Error(ErrorKind::kUnavailable,
                  fmt::format("the control loop was {:.0f} ms late (limit {} ms): emergency stop",
                              std::chrono::duration<double, std::milli>(late).count(),
                              options_.deadline_late.count()));
    }
    previous_offsets_ = offsets_;
    offsets_ = servo_map_.joint_offsets_rad(command);
    send(servo_map_.angles(command));
  }

  bool settle(long, const Sensors&, const BrainStepReport&) override { return false; }

  void stand() override {
    // A session ended by SIGINT/SIGTERM ends in the emergency stop, whichever step the
    // signal came in; the emergency stop, once written, holds.
    if (emergency_stop_asked()) emergency_stop("a stop was asked");
    if (stopped_) return;
    send(servo_map_.angles(MotorCommand{}));
  }

  void describe(nlohmann::ordered_json& summary) const override {
    summary["backend"] = options_.dry_run ? "hardware (dry run)" : "hardware";
    summary["imu"] = imu_ != nullptr;
    summary["sonar"] = sonar_ != nullptr;
    summary["emergency_stop"] = stopped_;
    summary["imu_read_failures"] = imu_failures_;
    summary["servo_write_retries"] = servo_write_retries_;
    if (sonar_) summary["sonar_timeouts"] = sonar_->timeouts();
  }

 private:
  bool emergency_stop_asked() const {
    return options_.emergency_stop_asked && options_.emergency_stop_asked();
  }

  void read_sonar(Sensors& s) const {
    if (!sonar_) return;
    const float cm = sonar_->latest_cm();
    s.range_m = cm >= 400.0f ? kRangeMaxM : cm / 100.0f;
  }

  void say(const std::string& line) const {
    if (options_.log) options_.log(line);
  }

  void send(const FreenoveServoFrame& angles) {
    std::array<std::uint16_t, kLegChannels> ticks{};
    for (int i = 0; i < kLegChannels; ++i)
      ticks[i] = servo_pulse_ticks(angles[kFirstLegChannel + i]);
    try {
      servos_.set_off_ticks(kFirstLegChannel, ticks);
    } catch (const Error&) {
      ++servo_write_retries_;  // one glitch on the bus is retried once
      servos_.set_off_ticks(kFirstLegChannel, ticks);
    }
    ++steps_written_;
    if (options_.dry_run) {
      std::string line = fmt::format("dry run step {} servo deg", steps_written_);
      for (int i = 0; i < kLegChannels; ++i)
        line += fmt::format(" {}:{:.1f}", kFirstLegChannel + i, angles[kFirstLegChannel + i]);
      say(line);
    }
  }

  void emergency_stop(const std::string& why) {
    if (stopped_) return;
    stopped_ = true;
    say("emergency stop (" + why + "): every leg servo to neutral");
    send(servo_map_.neutral());
  }

  HardwareOptions options_;
  std::unique_ptr<I2cBus> bus_;
  FreenoveServoMap servo_map_;
  Pca9685 servos_;
  std::unique_ptr<Mpu6050> imu_;
  ImuFusion fusion_;
  std::unique_ptr<SonarThread> sonar_;
  ImuAxes axes_;
  float nominal_dt_s_;
  std::chrono::steady_clock::time_point last_read_{};
  long servo_write_retries_ = 0;
  JointArray offsets_{}, previous_offsets_{};
  std::chrono::steady_clock::time_point last_write_{};
  long steps_written_ = 0;
  long imu_failures_ = 0;
  int imu_failures_in_a_row_ = 0;
  bool stopped_ = false;
};

}  // namespace

ImuSample to_body_axes(const ImuAxes& axes, const ImuSample& chip) {
  ImuSample body;
  for (int axis = 0; axis < 3; ++axis) {
    body.accel_g[axis] = axes.sign[axis] * chip.accel_g[axes.chip_axis[axis]];
    body.gyro_deg_s[axis] = axes.sign[axis] * chip.gyro_deg_s[axes.chip_axis[axis]];
  }
  return body;
}

std::unique_ptr<RobotBackend> make_hardware_backend(std::unique_ptr<I2cBus> bus,
                                                    std::unique_ptr<SonarPins> sonar,
                                                    const HardwareOptions& options) {
  return std::make_unique<HardwareBackend>(std::move(bus), std::move(sonar), options);
}

std::unique_ptr<RobotBackend> open_hardware_backend(const HardwareOptions& options) {
  if (options.dry_run)
    return make_hardware_backend(std::make_unique<DryRunBus>(), nullptr, options);
  auto bus = open_linux_i2c_bus(options.i2c_device);
  std::unique_ptr<SonarPins> sonar;
  try {
    sonar = open_gpiod_sonar_pins(options.gpio_chip, options.sonar_trigger_line,
                                  options.sonar_echo_line);
  } catch (const Error& e) {
    if (options.log) options.log(std::string(e.what()) + ": running without the sonar");
  }
  return make_hardware_backend(std::move(bus), std::move(sonar), options);
}

ImuAxes parse_imu_axes(const std::string& text) {
  ImuAxes axes;
  std::array<bool, 3> used{};
  std::size_t start = 0;
  const auto bad = [&] {
    return Error(ErrorKind::kInvalidArgument,
                 "--imu-axes '" + text +
                     "' is not three of x, y, z, each once, each maybe with '-' (such as y,-x,z)");
  };
  for (int axis = 0; axis < 3; ++axis) {
    const std::size_t end = axis < 2 ? text.find(',', start) : text.size();
    if (end == std::string::npos || start > text.size()) throw bad();
    std::string token = text.substr(start, end - start);
    start = end + 1;
    float sign = 1.0f;
    if (!token.empty() && token[0] == '-') {
      sign = -1.0f;
      token.erase(0, 1);
    }
    if (token.size() != 1 || token[0] < 'x' || token[0] > 'z' || used[token[0] - 'x']) throw bad();
    used[token[0] - 'x'] = true;
    axes.chip_axis[axis] = token[0] - 'x';
    axes.sign[axis] = sign;
  }
  return axes;
}

HardwareProbe probe_hardware(I2cBus& bus, SonarPins* sonar, const ImuAxes& axes,
                             const std::string& sonar_missing) {
  HardwareProbe p;
  p.servo_board = bus.probe(kServoBoardAddress);
  p.imu = bus.probe(kImuAddress);
  p.report += fmt::format("I2C bus {}\n", bus.name());
  p.report += fmt::format("  0x40 PCA9685 servo board: {}\n", p.servo_board ? "found" : "MISSING");
  if (p.imu) {
    try {
      Mpu6050 imu(bus);
      p.imu_who_am_i = imu.set_up(sleep_for_real);
      const ImuSample s = to_body_axes(axes, imu.read_raw());
      ImuFusion tilt;
      tilt.update(s, 0.02f);  // the first sample: the attitude from gravity alone
      p.imu_pitch_deg = tilt.angles().pitch_deg;
      p.imu_roll_deg = tilt.angles().roll_deg;
      p.report += fmt::format(
          "  0x68 MPU6050 IMU: found (WHO_AM_I 0x{:02x}), accel {:.2f} {:.2f} {:.2f} g, gyro "
          "{:.1f} {:.1f} {:.1f} deg/s\n"
          "    pitch {:.1f} deg, roll {:.1f} deg: nose down must raise pitch and right side "
          "down raise roll (else set --imu-axes)\n",
          p.imu_who_am_i, s.accel_g[0], s.accel_g[1], s.accel_g[2], s.gyro_deg_s[0],
          s.gyro_deg_s[1], s.gyro_deg_s[2], p.imu_pitch_deg, p.imu_roll_deg);
    } catch (const Error& e) {
      p.report += std::string("  0x68 MPU6050 IMU: answers but fails: ") + e.what() + "\n";
    }
  } else {
    p.report += "  0x68 MPU6050 IMU: missing (the robot runs as if upright)\n";
  }
  if (sonar) {
    HcSr04 ranger(*sonar);
    for (int i = 0; i < kSonarMedianOf; ++i) p.sonar_cm = ranger.measure_cm();
    p.sonar_timeouts = ranger.timeouts();
    p.report += fmt::format("  HC-SR04 sonar: {:.1f} cm (median of 5; {} of 5 timed out)\n",
                            p.sonar_cm, p.sonar_timeouts);
  } else {
    p.report += "  HC-SR04 sonar: " + sonar_missing + " (the robot sees nothing in range)\n";
  }
  return p;
}

HardwareProbe probe_hardware(const HardwareOptions& options) {
  const ImuAxes axes = parse_imu_axes(options.imu_axes);
  if (options.dry_run) {
    DryRunBus bus;
    return probe_hardware(bus, nullptr, axes, "not used in a dry run");
  }
  auto bus = open_linux_i2c_bus(options.i2c_device);
  std::unique_ptr<SonarPins> sonar;
  std::string sonar_missing;
  try {
    sonar = open_gpiod_sonar_pins(options.gpio_chip, options.sonar_trigger_line,
                                  options.sonar_echo_line);
  } catch (const Error& e) {
    // EBUSY: another program (the kit's own server, the flocke-robot service) holds the
    // lines; `gpioinfo` shows which.
    sonar_missing = e.what();
  }
  return probe_hardware(*bus, sonar.get(), axes, sonar_missing);
}

}  // namespace flocke::robot
