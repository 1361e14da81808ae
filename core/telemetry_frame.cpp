// Telemetry frame filling.
#include "core/telemetry_frame.h"

#include <string>

#include "proto/error.h"

namespace flocke {

void fill_frame(std::uint64_t sequence, double time_s, const Sensors& s,
                const MotorCommand& command, const BrainStepReport& r, proto::Frame& frame) {
  frame.set_sequence(sequence);
  frame.set_time_s(time_s);
  frame.mutable_joint_angle_rad()->Resize(kMotorCount, 0.0f);
  frame.mutable_joint_velocity_rad_s()->Resize(kMotorCount, 0.0f);
  frame.mutable_command()->Resize(kMotorCount, 0.0f);
  for (int j = 0; j < kMotorCount; ++j) {
    frame.set_joint_angle_rad(j, s.joint_angle_rad[j]);
    frame.set_joint_velocity_rad_s(j, s.joint_velocity_rad_s[j]);
    frame.set_command(j, command.u[j]);
  }
  frame.set_roll_rad(s.roll_rad);
  frame.set_pitch_rad(s.pitch_rad);
  frame.set_yaw_rad(s.yaw_rad);
  frame.set_gyro_x_rad_s(s.gyro_x_rad_s);
  frame.set_gyro_y_rad_s(s.gyro_y_rad_s);
  frame.set_gyro_z_rad_s(s.gyro_z_rad_s);
  frame.set_upright(s.upright);
  frame.set_fallen(s.fallen);
  frame.set_range_m(s.range_m);
  frame.set_competence(r.competence);
  frame.set_cpg_weight(r.cpg_weight);
  frame.set_dopamine(r.dopamine);
  frame.set_norepinephrine(r.norepinephrine);
  frame.set_firing_fraction(r.firing_fraction);
  frame.set_reward(r.reward);
  frame.set_mean_abs_correction(r.mean_abs_correction);
  frame.set_steer(r.steer);
  frame.set_height_m(s.height_m);
  frame.set_forward_velocity_m_s(s.forward_velocity_m_s);
  frame.set_lateral_velocity_m_s(s.lateral_velocity_m_s);
  frame.set_forward_progress_m(s.forward_progress_m);
  frame.set_light_brightness(s.light_brightness);
  frame.set_light_heading(s.light_heading);
  frame.set_ball_visible(s.ball_visible);
  frame.set_ball_distance_m(s.ball_distance_m);
  frame.set_ball_heading(s.ball_heading);
  frame.set_dt_s(s.dt_s);
  frame.set_episode_reset(false);
  frame.set_actor_share(r.mean_abs_command > 0.0f ? r.mean_abs_actor_part / r.mean_abs_command
                                                  : 0.0f);
  frame.set_compute_us(0.0f);
}

Sensors sensors_from_frame(const proto::Frame& f) {
  if (f.joint_angle_rad_size() != kMotorCount || f.joint_velocity_rad_s_size() != kMotorCount) {
    throw Error(ErrorKind::kInvalidArgument,
                "frame " + std::to_string(f.sequence()) + " has " +
                    std::to_string(f.joint_angle_rad_size()) + " joint angles and " +
                    std::to_string(f.joint_velocity_rad_s_size()) +
                    " joint velocities, not 12 each: it cannot be replayed");
  }
  Sensors s;
  for (int j = 0; j < kMotorCount; ++j) {
    s.joint_angle_rad[j] = f.joint_angle_rad(j);
    s.joint_velocity_rad_s[j] = f.joint_velocity_rad_s(j);
  }
  s.pitch_rad = f.pitch_rad();
  s.roll_rad = f.roll_rad();
  s.yaw_rad = f.yaw_rad();
  s.gyro_x_rad_s = f.gyro_x_rad_s();
  s.gyro_y_rad_s = f.gyro_y_rad_s();
  s.gyro_z_rad_s = f.gyro_z_rad_s();
  s.upright = f.upright();
  s.fallen = f.fallen();
  s.height_m = f.height_m();
  s.forward_velocity_m_s = f.forward_velocity_m_s();
  s.lateral_velocity_m_s = f.lateral_velocity_m_s();
  s.forward_progress_m = f.forward_progress_m();
  s.range_m = f.range_m();
  s.light_brightness = f.light_brightness();
  s.light_heading = f.light_heading();
  s.ball_visible = f.ball_visible();
  s.ball_distance_m = f.ball_distance_m();
  s.ball_heading = f.ball_heading();
  s.dt_s = f.dt_s();
  return s;
}

MotorCommand command_from_frame(const proto::Frame& f) {
  if (f.command_size() != kMotorCount) {
    throw Error(ErrorKind::kInvalidArgument, "frame " + std::to_string(f.sequence()) + " has " +
                                                 std::to_string(f.command_size()) +
                                                 " command values, not 12");
  }
  MotorCommand c;
  for (int j = 0; j < kMotorCount; ++j) c.u[j] = f.command(j);
  return c;
}

void fill_step_frame(std::uint64_t sequence, double time_s, const Sensors& sensors,
                     const MotorCommand& command, const Brain& brain, const StepExtras& extras,
                     proto::Frame& frame) {
  fill_frame(sequence, time_s, sensors, command, brain.report(), frame);
  frame.set_episode_reset(extras.episode_reset);
  if (extras.has_position) {
    frame.set_x_m(extras.x_m);
    frame.set_y_m(extras.y_m);
  }
  if (extras.with_spikes)
    fill_spike_bits(brain.network().step_spike_count(), *frame.mutable_spikes());
  else
    frame.clear_spikes();
}

void fill_spike_bits(const Eigen::ArrayXf& step_spike_count, std::string& bits) {
  const auto neurons = static_cast<std::size_t>(step_spike_count.size());
  bits.resize((neurons + 7) / 8);
  const float* count = step_spike_count.data();
  // A byte of eight comparisons at a time, with no branch: GCC vectorises it.
  for (std::size_t byte = 0; byte < bits.size(); ++byte) {
    unsigned value = 0;
    for (std::size_t bit = 0; bit < 8; ++bit) {
      const std::size_t i = byte * 8 + bit;
      value |= static_cast<unsigned>(i < neurons && count[i] > 0.0f) << bit;
    }
    bits[byte] = static_cast<char>(value);
  }
}

}  // namespace flocke
