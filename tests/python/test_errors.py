"""Each error kind is raised as its own flocke.Error subclass, for its cause, with the
server's message."""

import socket

import pytest

import flocke


def test_an_unknown_brain_is_not_found_with_its_name(client):
    with pytest.raises(flocke.NotFound, match="nobody-here") as caught:
        client.pull("nobody-here")
    assert isinstance(caught.value, flocke.Error) and caught.value.kind == "not found"


def test_a_token_nobody_holds_is_unauthorized(server):
    with pytest.raises(flocke.Unauthorized):
        flocke.connect(server.address, "f" * 64)


def test_no_token_at_all_says_where_one_comes_from(server, tmp_path, monkeypatch):
    monkeypatch.delenv("FLOCKE_TOKEN", raising=False)
    with pytest.raises(flocke.Unauthorized, match="FLOCKE_TOKEN"):
        flocke.connect(server.address, data_dir=str(tmp_path))


def test_a_viewer_that_creates_a_brain_is_denied(server, client):
    viewer = client.add_principal("watcher", "user", "viewer")
    with server.connect(viewer) as weak:
        assert weak.whoami.role == "viewer"
        weak.brains()  # reading is allowed
        with pytest.raises(flocke.PermissionDenied):
            weak.create_brain("mine")


def test_a_bad_name_is_an_invalid_argument(client):
    with pytest.raises(flocke.InvalidArgument):
        client.create_brain("no spaces allowed")


def test_a_second_brain_of_one_name_is_a_conflict(client):
    client.create_brain("twice")
    with pytest.raises(flocke.Conflict):
        client.create_brain("twice")


def test_a_closed_port_is_unavailable():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    with pytest.raises(flocke.Unavailable, match="cannot reach"):
        flocke.connect(f"127.0.0.1:{port}", "x" * 64)


def test_a_peer_that_speaks_http_is_a_protocol_error(server):
    with pytest.raises(flocke.ProtocolError, match="over the cap"):
        flocke.connect(f"127.0.0.1:{server.http_port}", server.admin_token)


def test_bytes_that_are_no_brain_are_corrupt(tmp_path):
    with pytest.raises(flocke.Corrupt):
        flocke.State.from_bytes(b"\xff\x00 no brain")
    path = tmp_path / "junk.brain"
    path.write_bytes(b"junk" * 100)
    with pytest.raises(flocke.Corrupt):
        flocke.State.read(path)


def test_a_missing_brain_file_is_not_found(tmp_path):
    with pytest.raises(flocke.NotFound):
        flocke.State.read(tmp_path / "absent.brain")


def test_a_state_with_a_non_finite_value_is_refused_before_it_is_written(client, tmp_path):
    client.create_brain("nan")
    state = client.pull("nan")
    state["snn.v"][0] = float("nan")
    with pytest.raises(flocke.InvalidArgument, match="snn.v"):
        state.write(tmp_path / "nan.brain")
    with pytest.raises(flocke.InvalidArgument):
        client.push("nan", state)


def test_a_state_over_the_frame_cap_is_too_large(client):
    client.create_brain("huge")
    one = client.pull("huge").to_bytes()
    # Serialised messages concatenate into one with every repeated field repeated: a state
    # of the same tensors many times over, past the wire's frame cap.
    cap = client.whoami.max_frame_bytes
    huge = flocke.State.from_bytes(one * (cap // len(one) + 2))
    with pytest.raises(flocke.TooLarge):
        client.push("huge", huge)
    assert len(client.log("huge")) == 1


def test_a_push_of_something_that_is_no_state_is_a_type_error_naming_it(client):
    with pytest.raises(TypeError, match="flocke.State.*not int"):
        client.push("anything", 42)


def test_a_port_out_of_range_is_an_invalid_argument_not_another_port():
    with pytest.raises(flocke.InvalidArgument, match="1 to 65535"):
        flocke.connect("127.0.0.1:99999", "x" * 64)


def test_every_error_kind_has_its_own_class_under_flocke_error():
    classes = [flocke.InvalidArgument, flocke.NotFound, flocke.Conflict, flocke.Corrupt,
               flocke.TooLarge, flocke.SchemaError, flocke.IoError, flocke.Unavailable,
               flocke.LinkLost, flocke.Unauthorized, flocke.PermissionDenied,
               flocke.ProtocolError, flocke.InternalError]
    assert len({c.kind for c in classes}) == len(classes)
    assert all(issubclass(c, flocke.Error) and c.__doc__ for c in classes)


def test_a_server_killed_mid_call_is_a_lost_link_not_a_busy_server(tmp_path):
    from conftest import Server
    s = Server(tmp_path)
    c = s.connect()
    c.create_brain("rex")
    s.process.kill()
    s.process.wait()
    with pytest.raises(flocke.LinkLost):
        c.brains()


def test_a_state_of_a_newer_format_is_a_schema_error_and_is_not_written(tmp_path):
    current = flocke.Brain(seed=1).state().to_bytes()
    newer = flocke.State.from_bytes(current + b"\x08\x02")  # format_version = 2
    with pytest.raises(flocke.SchemaError, match="format 2"):
        newer.check()
    with pytest.raises(flocke.SchemaError):
        newer.write(tmp_path / "newer.brain")
    assert not (tmp_path / "newer.brain").exists()


def test_a_file_system_that_refuses_the_write_is_an_io_error_naming_the_file():
    with pytest.raises(flocke.IoError, match="/sys/flocke.brain"):
        flocke.Brain(seed=1).state().write("/sys/flocke.brain")
