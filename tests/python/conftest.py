"""A real flocke-server for each test module, on a fresh data folder and free ports, and
the C++ programs beside it (paths from ctest's environment, tests/python/CMakeLists.txt)."""

import os
import pathlib
import subprocess
import time

import pytest

import flocke

BIN = pathlib.Path(os.environ.get("FLOCKE_BIN", "build/bin"))


def program(name):
    """A C++ program: $<NAME>_BINARY (FLOCKE_COMMAND_TRACE_BINARY, ...) else FLOCKE_BIN/name."""
    path = pathlib.Path(os.environ.get(name.upper().replace("-", "_") + "_BINARY", BIN / name))
    if not path.exists():
        pytest.fail(f"{path} is not built (cmake --build build); FLOCKE_BIN names the folder")
    return str(path)


class Server:
    def __init__(self, folder, workers=1):
        self.data = folder / "data"
        self.data.mkdir(parents=True)
        ready = folder / "ready"
        self.log_path = folder / "server.log"
        with open(self.log_path, "w") as log:
            self.process = subprocess.Popen(
                [program("flocke-server"), "--data", str(self.data), "--listen", "127.0.0.1:0",
                 "--http", "127.0.0.1:0", "--ready-file", str(ready), "--workers", str(workers)],
                stdout=log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 30
        while not ready.exists():
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("flocke-server did not start:\n" + self.log_path.read_text())
            time.sleep(0.02)
        port, self.http_port = (int(x) for x in ready.read_text().split())
        self.address = f"127.0.0.1:{port}"
        self.admin_token = (self.data / "admin.token").read_text().split()[0]

    def connect(self, token=None):
        return flocke.connect(self.address, token or self.admin_token)

    def cli(self, *args, token=None, check=True):
        """Runs the C++ command line against this server; its standard output."""
        result = subprocess.run(
            [program("flocke"), "--server", self.address, "--token", token or self.admin_token,
             *args], capture_output=True, text=True, timeout=120)
        if check and result.returncode != 0:
            raise AssertionError(f"flocke {' '.join(args)} exited {result.returncode}:\n"
                                 f"{result.stdout}{result.stderr}")
        return result

    def stop(self):
        self.process.terminate()
        try:
            self.process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.process.kill()


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("server"))
    yield s
    s.stop()


@pytest.fixture()
def client(server):
    with server.connect() as c:
        yield c


def run_robot(server, brain, token, folder, steps, rate_hz=0, wait=True):
    """flocke-robot on the synthetic body: a real robot session streamed to the server."""
    args = [program("flocke-robot"), "--server", server.address, "--token", token,
            "--brain", brain, "--backend", "synthetic", "--steps", str(steps),
            "--rate", str(rate_hz), "--spool", str(folder / "spool"), "--quiet", "--json"]
    if not wait:
        return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    result = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout
