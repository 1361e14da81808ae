"""Brains and versions from Python, against the C++ command line on one real server."""

import subprocess

import numpy as np
import pytest

import flocke
from conftest import program


def trace_brain(folder, seed, steps=300):
    """A brain file made by C++ (flocke-command-trace: a fresh brain run on the synthetic body)."""
    path = folder / f"seed{seed}.brain"
    subprocess.run([program("flocke-command-trace"), "--fresh-seed", str(seed), "--steps",
                    str(steps), "--save", str(path)], check=True, capture_output=True)
    return path


def test_a_brain_pushed_by_cpp_is_pulled_changed_and_pushed_by_python_and_pulled_by_cpp_bit_identical(
        server, client, tmp_path):
    made = trace_brain(tmp_path, seed=3)
    server.cli("brain", "import", "rex", str(made))  # pushed by C++

    state = client.pull("rex")
    assert state == flocke.State.read(made), "the pull is not the state C++ pushed"
    assert state.version.id == client.brain("rex").head.id
    v = state["snn.v"]
    assert isinstance(v, np.ndarray) and v.dtype == np.float32 and len(v) == state.neuron_count

    v[:10] += 1.5                       # changed in place, through the arrays
    state["topology.weight"][0] *= 0.5
    expected = tmp_path / "expected.brain"
    state.write(expected)
    pushed = client.push("rex", state, message="python: v + 1.5")
    assert pushed.new_version and pushed.version.parents == [state.version.id]

    checked_out = tmp_path / "checked_out.brain"
    server.cli("version", "pull", "rex", "-o", str(checked_out))  # checked out by C++
    assert checked_out.read_bytes() == expected.read_bytes()
    assert checked_out.read_bytes() != made.read_bytes()  # the change is what was stored
    compare = subprocess.run([program("flocke-command-trace"), "--compare-states", str(expected),
                              str(checked_out)], capture_output=True, text=True)
    assert compare.returncode == 0, compare.stdout + compare.stderr
    np.testing.assert_array_equal(flocke.State.read(checked_out)["snn.v"][:10],
                                  flocke.State.read(made)["snn.v"][:10] + np.float32(1.5))


def test_log_diff_tag_rollback_and_undo_move_the_refs_as_the_cli_shows(server, client):
    client.create_brain("ada", seed=5)
    first = client.brain("ada").head.id
    state = client.pull("ada")
    state["snn.v"][:] = -70.0
    second = client.push("ada", state, message="flat v").version.id
    assert [v.id for v in client.log("ada")] == [second, first]
    assert client.diff("ada", first, second)["from"] == first
    client.tag("ada", "good", first)
    assert client.brain("ada").refs["good"] == first
    client.rollback("ada", first, why="test")
    assert client.brain("ada").head.id == first
    client.undo("ada")
    assert client.brain("ada").head.id == second
    shown = server.cli("--json", "brain", "show", "ada").stdout
    assert second in shown and first in shown
    assert [m.ref for m in client.ref_log("ada")][:1] == ["head"]


def test_a_push_on_a_parent_that_is_no_longer_head_is_a_conflict_and_stores_nothing(client):
    client.create_brain("cas")
    a = client.pull("cas")
    b = client.pull("cas")
    a["snn.v"][0] = -60.0
    client.push("cas", a)
    b["snn.v"][0] = -50.0
    before = len(client.log("cas"))
    with pytest.raises(flocke.Conflict):
        client.push("cas", b)
    assert len(client.log("cas")) == before
    kept = client.push("cas", b, branch_on_conflict="b-side")
    assert kept.ref == "b-side"


def test_a_tensor_set_from_an_array_of_another_size_is_refused_and_left_as_it_was(client):
    client.create_brain("size")
    state = client.pull("size")
    before = state["snn.v"].copy()
    with pytest.raises(flocke.InvalidArgument, match="holds"):
        state["snn.v"] = np.zeros(3)
    np.testing.assert_array_equal(state["snn.v"], before)
    state["snn.v"] = np.full(len(before), -65.0)
    assert (state["snn.v"] == -65.0).all()
