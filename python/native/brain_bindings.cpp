// flocke.Sensors, flocke.Brain and flocke.SyntheticBody: the same core as flocke-robot, so a
// researcher drives a brain from their own simulator and gets C++'s commands bit for bit.
#include <pybind11/numpy.h>

#include <cstring>
#include <memory>

#include "bindings.h"
#include "client/lib/session_brain.h"
#include "core/brain.h"
#include "core/brain_state.h"
#include "core/synthetic_body.h"

namespace flocke::python {
namespace {

namespace py = pybind11;

// A joint array of `owner` as a numpy view, so `sensors.joint_angle_rad[3] = 0.1` writes it.
py::array joint_view(JointArray& joints, py::handle owner) {
  return py::array_t<float>({static_cast<py::ssize_t>(kMotorCount)}, {sizeof(float)}, joints.data(),
                            owner);
}

void set_joints(JointArray& joints, const py::array_t<float, py::array::forcecast>& values,
                const char* what) {
  if (values.size() != kMotorCount)
    throw Error(ErrorKind::kInvalidArgument, std::string(what) + " takes " +
                                                 std::to_string(kMotorCount) + " values, not " +
                                                 std::to_string(values.size()));
  std::memcpy(joints.data(), values.data(), sizeof(float) * kMotorCount);
}

// The Brain and the command its steps write into, so step() allocates nothing in C++.
struct PyBrain {
  explicit PyBrain(Brain b) : brain(std::move(b)) {}
  Brain brain;
  MotorCommand command;
};

client::SessionBrainSpec spec_of(const std::string& body, const std::string& preset,
                                 std::uint64_t seed, const std::string& cpg) {
  client::SessionBrainSpec spec;
  spec.body = body;
  spec.preset = preset;
  spec.fresh_seed = seed;
  spec.cpg = cpg_kind_from_name(cpg);
  return spec;
}

}  // namespace

void bind_brain(py::module_& m) {
  py::class_<Sensors>(m, "Sensors", R"(What a body reports for one control step (core's
Sensors): joint angles and velocities (12 each, numpy views), IMU, range, light, ball,
height and velocities (NaN where unknown) and dt_s. A reading that is not a finite number is
treated as missing by the brain.)")
      .def(py::init<>())
      .def_property(
          "joint_angle_rad",
          [](py::object self) { return joint_view(self.cast<Sensors&>().joint_angle_rad, self); },
          [](Sensors& s, py::array_t<float, py::array::forcecast> v) {
            set_joints(s.joint_angle_rad, v, "joint_angle_rad");
          })
      .def_property(
          "joint_velocity_rad_s",
          [](py::object self) {
            return joint_view(self.cast<Sensors&>().joint_velocity_rad_s, self);
          },
          [](Sensors& s, py::array_t<float, py::array::forcecast> v) {
            set_joints(s.joint_velocity_rad_s, v, "joint_velocity_rad_s");
          })
      .def_readwrite("pitch_rad", &Sensors::pitch_rad)
      .def_readwrite("roll_rad", &Sensors::roll_rad)
      .def_readwrite("yaw_rad", &Sensors::yaw_rad)
      .def_readwrite("gyro_x_rad_s", &Sensors::gyro_x_rad_s)
      .def_readwrite("gyro_y_rad_s", &Sensors::gyro_y_rad_s)
      .def_readwrite("gyro_z_rad_s", &Sensors::gyro_z_rad_s)
      .def_readwrite("upright", &Sensors::upright)
      .def_readwrite("fallen", &Sensors::fallen)
      .def_readwrite("height_m", &Sensors::height_m)
      .def_readwrite("forward_velocity_m_s", &Sensors::forward_velocity_m_s)
      .def_readwrite("lateral_velocity_m_s", &Sensors::lateral_velocity_m_s)
      .def_readwrite("forward_progress_m", &Sensors::forward_progress_m)
      .def_readwrite("range_m", &Sensors::range_m)
      .def_readwrite("light_brightness", &Sensors::light_brightness)
      .def_readwrite("light_heading", &Sensors::light_heading)
      .def_readwrite("ball_visible", &Sensors::ball_visible)
      .def_readwrite("ball_distance_m", &Sensors::ball_distance_m)
      .def_readwrite("ball_heading", &Sensors::ball_heading)
      .def_readwrite("dt_s", &Sensors::dt_s);

  py::class_<BrainStepReport>(m, "StepReport", "What the last step did (core's BrainStepReport).")
      .def_readonly("missing_readings", &BrainStepReport::missing_readings)
      .def_readonly("reward", &BrainStepReport::reward)
      .def_readonly("competence", &BrainStepReport::competence)
      .def_readonly("cpg_weight", &BrainStepReport::cpg_weight)
      .def_readonly("dopamine", &BrainStepReport::dopamine)
      .def_readonly("norepinephrine", &BrainStepReport::norepinephrine)
      .def_readonly("firing_fraction", &BrainStepReport::firing_fraction)
      .def_readonly("mean_abs_correction", &BrainStepReport::mean_abs_correction)
      .def_readonly("steer", &BrainStepReport::steer)
      .def_readonly("synapses_changed", &BrainStepReport::synapses_changed);

  py::class_<PyBrain>(m, "Brain", R"(A brain, the same code flocke-robot runs.

Brain(body="freenove", seed=1, preset="", cpg="sine") is a fresh brain with the body's
defaults (preset "" = the body's own); Brain.from_state(state, body) restores a saved one.
step(sensors) runs one control step and returns the 12 motor commands in [-1, 1].)")
      .def(py::init([](const std::string& body, std::uint64_t seed, const std::string& preset,
                       const std::string& cpg) {
             auto b = std::make_unique<PyBrain>(
                 client::make_session_brain(spec_of(body, preset, seed, cpg), nullptr));
             b->brain.begin_session();
             return b;
           }),
           py::arg("body") = "freenove", py::arg("seed") = 1, py::arg("preset") = "",
           py::arg("cpg") = "sine")
      .def_static(
          "from_state",
          [](const proto::BrainState& state, const std::string& body) {
            auto b = std::make_unique<PyBrain>(
                client::make_session_brain(spec_of(body, "", 1, "sine"), &state));
            b->brain.begin_session();
            return b;
          },
          py::arg("state"), py::arg("body") = "freenove",
          "A saved state (a pulled version, a brain file) restored into the body's configuration.")
      .def(
          "step",
          [](PyBrain& b, const Sensors& sensors) {
            b.brain.step(sensors, b.command);
            py::array_t<float> out(kMotorCount);
            std::memcpy(out.mutable_data(), b.command.u.data(), sizeof(float) * kMotorCount);
            return out;
          },
          py::arg("sensors"), "One control step; the 12 commands as a new float32 array.")
      .def_property_readonly("report", [](const PyBrain& b) { return b.brain.report(); })
      .def_property_readonly("preset", [](const PyBrain& b) { return b.brain.config().preset; })
      .def_property_readonly("seed", [](const PyBrain& b) { return b.brain.config().seed; })
      .def_property_readonly("total_steps",
                             [](const PyBrain& b) { return b.brain.counters().total_steps; })
      .def(
          "state",
          [](const PyBrain& b) {
            return std::make_shared<proto::BrainState>(save_brain_state(b.brain));
          },
          "The brain's state now, to push or write (a session counted as ended is not implied).")
      .def(
          "end_session", [](PyBrain& b) { b.brain.end_session(); },
          "Counts the session as one the brain lived through (before state(), to push it as a "
          "session's end).")
      .def(
          "reset_episode", [](PyBrain& b) { b.brain.reset_episode(); },
          "After the body was reset (a fall, a wall): episode state cleared, learning kept.");

  py::class_<SyntheticBody>(m, "SyntheticBody", R"(The kinematic stand-in body of flocke-demo and
flocke-command-trace: deterministic for a seed.)")
      .def(py::init<std::uint64_t>(), py::arg("seed") = 1)
      .def(
          "sensors", [](const SyntheticBody& b) { return b.sensors(); },
          "A copy of its Sensors now.")
      .def(
          "apply",
          [](SyntheticBody& b, py::array_t<float, py::array::forcecast> u) {
            MotorCommand c;
            set_joints(c.u, u, "apply");
            b.apply(c);
          },
          py::arg("command"), "Advances one control period under 12 commands.")
      .def_property_readonly("distance_m", &SyntheticBody::distance_m);
}

}  // namespace flocke::python
