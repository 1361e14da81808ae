"""examples/ab_figure.py on a reduced A/B run made by the C++ `flocke ab`: it finds the
run's three arms and writes the figure, headless."""

import pathlib
import subprocess
import sys

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "ab_figure.py"


def test_the_ab_example_reads_the_three_arms_and_saves_the_figure(server, tmp_path):
    server.cli("ab", "--brain", "demo", "--prepare", "--prepare-sessions", "1",
               "--prepare-steps", "2500", "--steps", "400", "--seeds", "2")
    out = tmp_path / "ab.png"
    result = subprocess.run([sys.executable, str(EXAMPLE), "--server", server.address, "--token",
                             server.admin_token, "--brain", "demo", "--out", str(out)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = [l for l in result.stdout.splitlines() if " seed " in l]
    assert [l.split(":")[0] for l in lines] == ["A"] * 2 + ["B"] * 2 + ["C"] * 2
    assert all("400 steps" in l for l in lines)
    b_start = [float(l.split("competence ")[1].split(" ")[0]) for l in lines[2:4]]
    a_start = [float(l.split("competence ")[1].split(" ")[0]) for l in lines[:2]]
    assert min(b_start) > max(a_start), "the loaded arm did not start ahead of the fresh one"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 20_000


def test_a_brain_without_ab_runs_is_told_so(server, tmp_path):
    with server.connect() as c:
        c.create_brain("plain")
    result = subprocess.run([sys.executable, str(EXAMPLE), "--server", server.address, "--token",
                             server.admin_token, "--brain", "plain", "--out", str(tmp_path / "x.png")],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode != 0 and "no refs ab/" in result.stderr
