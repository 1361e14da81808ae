// Telemetry frame filling.
#include "core/telemetry_frame.h"

namespace flocke {

void fill_frame(std::uint64_t sequence, double time_s, const Sensors& s,
                const MotorCommand& command, const BrainStepReport& r, proto::Frame& frame) {
  frame.set_sequence(sequence);
  frame.set_time_s(time_s);
  frame.mutable_joint_angle_rad()->Resize(kMotorCount, 0.0f);
  frame.mutable_command()->Resize(kMotorCount, 0.0f);
  for (int j = 0; j < kMotorCount; ++j) {
    frame.set_joint_angle_rad(j, s.joint_angle_rad[j]);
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
}

}  // namespace flocke
