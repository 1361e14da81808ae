#!/usr/bin/python3
"""`import flocke`'s speed beside its C++ baseline, in one run on one real flocke-server
(issue 25's figures; it measures, it asserts nothing):

  1. pull of a go2 brain: Client.pull() with every tensor taken as a numpy array, against
     flocke-wire-bench --pull-from (client::Registry::pull in C++), rounds interleaved;
  2. a 100,000-frame session (flocke-robot on the synthetic body) into a pandas DataFrame:
     Client.to_pandas(), and the parts (Client.frames(), the DataFrame from the array).

  PYTHONPATH=build/python tests/bench/python_bench.py [--build build] [--rounds 30]
"""
import argparse
import json
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "python"))
from conftest import Server  # noqa: E402  (the tests' server: a fresh folder, free ports)

import flocke  # noqa: E402


def cpp_pull_p50_ms(bench, server, rounds):
    out = subprocess.run([bench, "--pull-from", server.address, "--token", server.admin_token,
                          "--brain", "go2", "--rounds", str(rounds)], check=True,
                         capture_output=True, text=True).stdout
    return float(out.split("p50 ")[1].split(" ms")[0]), out.strip()


def python_pull_ms(client):
    t0 = time.perf_counter()
    state = client.pull("go2")
    arrays = state.tensors  # every tensor as numpy
    elapsed = (time.perf_counter() - t0) * 1e3
    assert sum(a.size for a in arrays.values()) > 0
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--build", default="build")
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--settle-s", type=float, default=0.0,
                        help="wait this long after the session is written before reading it")
    args = parser.parse_args()
    build = pathlib.Path(args.build).resolve()
    import os
    os.environ.setdefault("FLOCKE_BIN", str(build / "bin"))
    bench = str(build / "tests" / "bench" / "flocke-wire-bench")

    with tempfile.TemporaryDirectory(prefix="flocke-python-bench-") as folder:
        server = Server(pathlib.Path(folder))
        try:
            client = server.connect()
            client.create_brain("go2", body="go2")
            size = len(client.pull("go2").to_bytes())
            print(f"1. pull of a go2 brain ({size / 1e6:.2f} MB), {args.rounds} rounds each, "
                  "C++ and Python in turn:")
            cpp, python = [], []
            for _ in range(3):
                p50, line = cpp_pull_p50_ms(bench, server, args.rounds)
                cpp.append(p50)
                python.append(statistics.median(python_pull_ms(client) for _ in range(args.rounds)))
            print(f"   C++    Registry::pull        p50 {statistics.median(cpp):7.2f} ms  (per batch {cpp})")
            print(f"   Python Client.pull + numpy   p50 {statistics.median(python):7.2f} ms  (per batch "
                  f"{[round(p, 2) for p in python]})")
            print(f"   ratio Python / C++: {statistics.median(python) / statistics.median(cpp):.2f}")

            token = client.add_principal("bench-dog", "robot")
            client.create_brain("dog")
            client.grant("bench-dog", "dog")
            t0 = time.perf_counter()
            out = subprocess.run([str(build / "bin" / "flocke-robot"), "--server", server.address,
                                  "--token", token, "--brain", "dog", "--backend", "synthetic",
                                  "--steps", str(args.frames), "--rate", "0", "--spool",
                                  str(pathlib.Path(folder) / "spool"), "--quiet", "--json"],
                                 check=True, capture_output=True, text=True).stdout
            session_id = json.loads(out)["session"]
            print(f"2. a {args.frames:,}-frame session (made in {time.perf_counter() - t0:.1f} s) "
                  "into pandas, 3 rounds:")
            time.sleep(args.settle_s)  # the store checkpoints the 100,000 frames just written
            whole, fetch, convert = [], [], []
            for _ in range(3):
                t0 = time.perf_counter()
                df = client.to_pandas(session_id)
                whole.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                frames = client.frames(session_id)
                fetch.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                flocke.to_pandas(frames)
                convert.append(time.perf_counter() - t0)
            assert len(df) == args.frames, len(df)
            print(f"   Client.to_pandas (fetch + DataFrame) median {statistics.median(whole):.3f} s "
                  f"{[round(x, 3) for x in whole]}")
            print(f"   of which Client.frames (the wire)    median {statistics.median(fetch):.3f} s")
            print(f"   and flocke.to_pandas (the array)     median {statistics.median(convert):.3f} s; "
                  f"{df.shape[0]:,} rows x {df.shape[1]} columns")
            client.close()
        finally:
            server.stop()


if __name__ == "__main__":
    main()
