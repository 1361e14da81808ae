"""flocke.Brain in Python gives the commands C++ gives, bit for bit."""

import subprocess

import numpy as np

import flocke
from conftest import program

STEPS = 10_000


def cpp_commands(seed, body="freenove", steps=STEPS):
    """flocke-command-trace's commands: hex floats, one line a step."""
    out = subprocess.run([program("flocke-command-trace"), "--fresh-seed", str(seed), "--body",
                          body, "--steps", str(steps)], check=True, capture_output=True,
                         text=True).stdout
    rows = [line.split()[2:] for line in out.splitlines() if line.startswith("step ")]
    return np.array([[float.fromhex(x) for x in row] for row in rows], dtype=np.float32)


def python_commands(seed, body="freenove", steps=STEPS):
    brain = flocke.Brain(body=body, seed=seed)
    synthetic = flocke.SyntheticBody(1)
    out = np.empty((steps, 12), dtype=np.float32)
    for i in range(steps):
        out[i] = brain.step(synthetic.sensors())
        synthetic.apply(out[i])
    return out


def test_a_brain_in_python_commands_what_cpp_commands_for_ten_thousand_steps_bit_for_bit():
    cpp = cpp_commands(seed=11)
    py = python_commands(seed=11)
    assert cpp.shape == (STEPS, 12)
    assert np.array_equal(py.view(np.uint32), cpp.view(np.uint32)), (
        f"first difference at step {np.argwhere(py != cpp)[0][0] + 1}")
    # The comparison can fail: another seed commands otherwise.
    assert not np.array_equal(python_commands(seed=12, steps=200), cpp[:200])


def test_a_go2_brain_in_python_commands_what_cpp_commands():
    assert np.array_equal(python_commands(5, "go2", 500).view(np.uint32),
                          cpp_commands(5, "go2", 500).view(np.uint32))


def test_a_pulled_state_restored_in_python_continues_as_the_brain_it_was_saved_from(tmp_path):
    brain = flocke.Brain(seed=4)
    body = flocke.SyntheticBody(2)
    for _ in range(300):
        body.apply(brain.step(body.sensors()))
    path = tmp_path / "mid.brain"
    brain.state().write(path)
    restored = flocke.Brain.from_state(flocke.State.read(path))
    for _ in range(200):  # both on the same sensors from here on
        sensors = body.sensors()
        u = brain.step(sensors)
        assert np.array_equal(u, restored.step(sensors))
        body.apply(u)


def test_sensors_take_twelve_joints_and_refuse_other_lengths():
    s = flocke.Sensors()
    s.joint_angle_rad = np.arange(12, dtype=np.float32)
    s.joint_angle_rad[3] = 9.0
    assert s.joint_angle_rad[3] == 9.0 and s.joint_angle_rad[4] == 4.0
    try:
        s.joint_velocity_rad_s = [1.0, 2.0]
    except flocke.InvalidArgument as e:
        assert "12" in str(e)
    else:
        raise AssertionError("two joint velocities were taken")
    nan_in = flocke.Sensors()
    nan_in.pitch_rad = float("nan")
    brain = flocke.Brain(seed=1)
    u = brain.step(nan_in)
    assert np.isfinite(u).all() and brain.report.missing_readings >= 1
