#!/usr/bin/env bash
# The dashboards' cost to the robots (issue 24): the same load, 500 robots at 50 Hz by
# default, with no dashboard and with 10 live dashboards open (flocke-load --dashboards:
# each watches one robot's session over the WebSocket, reading everything, and reads the
# fleet page's lists as the page does; --dashboard-poll 1 reads them ten times as often),
# each on a fresh server, the arms alternated ROUNDS times.
# Prints, per arm, the batch-ack latency p50/p99 and the server's RSS and CPU, and the
# p99 ratio of the medians (dashboards / none).
#
#   tests/load/run_dashboards.sh [--rounds N] [--build DIR] [-- FLOCKE-LOAD OPTIONS...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../../build"
rounds=2
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --) shift; break ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || set -- --robots 500 --rate-hz 50 --seconds 60
out="$(mktemp -d "${TMPDIR:-/tmp}/flocke-dashboards.XXXXXX")"
for round in $(seq 1 "$rounds"); do
  for dashboards in 0 10; do
    echo "run_dashboards.sh: round $round, $dashboards dashboards ($*)" >&2
    "$here/run_load.sh" --build "$build" -- "$@" --dashboards "$dashboards" --json \
      >"$out/r$round-d$dashboards.json"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, os, statistics, sys
out = sys.argv[1]
arms = {0: [], 10: []}
for name in sorted(os.listdir(out)):
    d = int(name.split('-d')[1].split('.')[0])
    arms[d].append(json.load(open(os.path.join(out, name))))
def med(runs, f):
    return statistics.median(f(r) for r in runs)
for d, runs in arms.items():
    print(f"{d:2d} dashboards: {len(runs)} runs; ack p50 {med(runs, lambda r: r['ack_latency_ms']['p50']):.2f} ms, "
          f"p99 {med(runs, lambda r: r['ack_latency_ms']['p99']):.2f} ms (each: "
          + ", ".join(f"{r['ack_latency_ms']['p99']:.2f}" for r in runs) + "); "
          f"server RSS peak {med(runs, lambda r: r['server']['rss_peak_mb']):.1f} MB, "
          f"CPU {med(runs, lambda r: r['server']['cpu_pct']):.0f} % of a core; "
          f"frames {med(runs, lambda r: r['frames']['acked'])} acked, lost {sum(r['frames']['lost'] for r in runs)}; "
          f"dashboard frames {med(runs, lambda r: r['dashboards']['frames'])}, "
          f"bytes {med(runs, lambda r: r['dashboards']['bytes'])}, polls {med(runs, lambda r: r['dashboards']['fleet_polls'])}")
p0 = med(arms[0], lambda r: r['ack_latency_ms']['p99'])
p10 = med(arms[10], lambda r: r['ack_latency_ms']['p99'])
print(f"p99 with 10 dashboards / without: {p10 / p0:.3f} ({(p10 / p0 - 1) * 100:+.1f} %)")
PY
echo "run_dashboards.sh: the runs' JSON: $out" >&2
