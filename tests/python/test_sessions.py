"""Sessions from Python: stored frames against the CSV export, and live frames while a
robot (flocke-robot on the synthetic body) streams."""

import io
import json
import time

import numpy as np
import pandas as pd
import pytest

import flocke
from conftest import run_robot


@pytest.fixture(scope="module")
def robot(server):
    with server.connect() as c:
        c.create_brain("dog")
        token = c.add_principal("dog-1", "robot")
        c.grant("dog-1", "dog")
    return token


def test_a_sessions_frames_equal_its_csv_export(server, client, robot, tmp_path):
    summary = json.loads(run_robot(server, "dog", robot, tmp_path, steps=1500))
    session_id = summary["session"]
    frames = client.frames(session_id, page_frames=400)  # several pages
    assert len(frames) == 1500 == client.session(session_id).frame_count
    assert frames.dtype == flocke.frame_dtype()
    assert (np.diff(frames["sequence"].astype(np.int64)) == 1).all()

    csv = pd.read_csv(io.StringIO(client.export_csv(session_id)))
    df = client.to_pandas(session_id)
    assert list(df.columns) == [c for c in csv.columns if c != "spikes"]
    for column in df.columns:
        mine, theirs = df[column].to_numpy(), csv[column].to_numpy()
        if mine.dtype == np.bool_:
            assert (mine == (theirs == 1)).all(), column
        elif mine.dtype == np.float64:  # the CSV's 9 significant digits
            np.testing.assert_allclose(mine, theirs, rtol=1e-8, err_msg=column)
        else:  # integers, and float32, which 9 significant digits give back exactly
            np.testing.assert_array_equal(mine, theirs.astype(mine.dtype), err_msg=column)
    assert df["competence"].iloc[-1] == frames["competence"][-1]


def test_live_frames_arrive_while_a_robot_streams_and_end_with_its_session(server, client, robot, tmp_path):
    process = run_robot(server, "dog", robot, tmp_path, steps=1500, rate_hz=150, wait=False)
    try:
        deadline = time.monotonic() + 30
        live = []
        while not live and time.monotonic() < deadline:
            live = [s for s in client.sessions(brain="dog", live_only=True)]
            time.sleep(0.05)
        assert live, "the robot's session never went live"
        session_id = live[0].id
        seen = []
        for frame in client.live(session_id, timeout_s=20):
            if not seen:
                assert process.poll() is None, "the first live frame came after the robot was done"
                assert client.session(session_id).status == "live"
            seen.append(int(frame["sequence"]))
        assert process.wait(timeout=60) == 0, process.stderr.read()
    finally:
        if process.poll() is None:
            process.kill()
    assert len(seen) > 100
    assert seen == sorted(seen) and len(set(seen)) == len(seen)
    assert client.session(session_id).status == "ended"
    assert seen[-1] == 1499


def test_frames_of_an_unknown_session_are_not_found(client):
    with pytest.raises(flocke.NotFound):
        client.frames(987654)


def connections_accepted(server):
    import urllib.request
    page = urllib.request.urlopen(f"http://127.0.0.1:{server.http_port}/metrics", timeout=10).read()
    line = next(l for l in page.decode().splitlines() if l.startswith("flocke_connections_total "))
    return int(float(line.split()[1]))


def test_a_robot_session_is_one_connection_to_the_server(server, robot, tmp_path):
    before = connections_accepted(server)
    run_robot(server, "dog", robot, tmp_path, steps=300)
    assert connections_accepted(server) - before == 1
