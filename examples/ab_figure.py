#!/usr/bin/env python3
"""The persistence experiment's newest A/B run as a figure: competence and distance over the
control steps, for each arm (A fresh, B loaded, C control) and seed.

It reads what `flocke ab` (the README's main command) stored: the brain's refs
ab/<run>/<arm><seed> name each arm's end version, whose session holds the frames.

    build/bin/flocke-server --data flocke-data &         # the main command's history
    PYTHONPATH=build/python /usr/bin/python3 examples/ab_figure.py --out ab.png
"""

import argparse
import re
import sys

import matplotlib

matplotlib.use("Agg")  # headless: a file, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import flocke  # noqa: E402

ARMS = {"a": ("A: fresh", "tab:red"), "b": ("B: loaded", "tab:blue"),
        "c": ("C: fresh + B's gate", "tab:green")}
REF = re.compile(r"^ab/(?P<run>[^/]+)/(?P<arm>[abc])(?P<seed>\d+)$")


def arm_sessions(client, brain, run=None):
    """{arm: [(seed, session id)]} of one run (the newest when run is None), and its name."""
    refs = client.brain(brain).refs
    runs = {}
    for ref, version in refs.items():
        m = REF.match(ref)
        if m:
            runs.setdefault(m["run"], []).append((m["arm"], int(m["seed"]), version))
    if not runs:
        raise SystemExit(f"brain {brain!r} has no refs ab/<run>/<arm><seed>: run `flocke ab` first")
    if run is None:
        run = max(runs)  # a run is named by its start time (unix ms), so the newest sorts last
    elif run not in runs:
        raise SystemExit(f"brain {brain!r} has no A/B run {run!r}; it has {', '.join(sorted(runs))}")
    versions = {v.id: v for v in client.log(brain)}
    arms = {}
    for arm, seed, version in sorted(runs[run]):
        arms.setdefault(arm, []).append((seed, versions[version].session_id))
    return run, arms


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", help="HOST:PORT (default $FLOCKE_SERVER, else 127.0.0.1:7433)")
    parser.add_argument("--token", help="default $FLOCKE_TOKEN, else DATA/admin.token")
    parser.add_argument("--data", default="flocke-data", help="the local server's data folder")
    parser.add_argument("--brain", default="demo")
    parser.add_argument("--run", help="the run's name (default: the newest)")
    parser.add_argument("--out", default="ab.png", help="the figure (PNG, SVG or PDF by suffix)")
    args = parser.parse_args()

    try:
        client = flocke.connect(args.server, args.token, data_dir=args.data)
        run, arms = arm_sessions(client, args.brain, args.run)
        fig, (competence_axes, distance_axes) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
        for arm, sessions in arms.items():
            label, color = ARMS[arm]
            for i, (seed, session_id) in enumerate(sessions):
                frames = client.frames(session_id)
                steps = frames["sequence"]
                distance_m = np.cumsum(np.nan_to_num(frames["forward_progress_m"]))
                kw = dict(color=color, alpha=0.85, linewidth=1.3, linestyle=["-", "--", ":"][i % 3],
                          label=f"{label}, seed {seed}")
                competence_axes.plot(steps, frames["competence"], **kw)
                distance_axes.plot(steps, distance_m, **kw)
                print(f"{label:22} seed {seed}: session {session_id}, {len(frames)} steps, "
                      f"competence {frames['competence'][0]:.3f} -> {frames['competence'][-1]:.3f}, "
                      f"{distance_m[-1]:.2f} m")
    except flocke.Error as e:
        sys.exit(f"ab_figure: {e}")
    competence_axes.set_ylabel("competence")
    competence_axes.set_ylim(-0.02, 1.02)
    competence_axes.set_title(f"brain {args.brain}, A/B run {run}")
    competence_axes.legend(fontsize=8, ncol=3, loc="center right", framealpha=0.9)
    distance_axes.set_ylabel("distance (m, forward progress)")
    distance_axes.set_xlabel("control step")
    for axes in (competence_axes, distance_axes):
        axes.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"ab_figure: wrote {args.out}")


if __name__ == "__main__":
    main()
