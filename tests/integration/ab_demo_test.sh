#!/bin/sh
# The README's main command on a fresh data folder, in reduced form: deploy/ab-demo.sh
# starts its own server, prepares the brain, prints the A/B/C table and stops the server.
# Checks the table's shape and the persistence it shows (B starts trained, A fresh).
set -eu
root=$1
bin=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
out="$work/out"
FLOCKE_BIN="$bin" FLOCKE_DATA="$work/flocke-data" FLOCKE_SERVER=127.0.0.1:1 \
  "$root/deploy/ab-demo.sh" --steps 400 --seeds 2 --prepare-steps 2500 --json >"$out" 2>"$work/err" || {
  cat "$work/err" >&2
  exit 1
}
python3 - "$out" <<'PY'
import json, sys
t = json.load(open(sys.argv[1]))
assert set(t) == {"A", "B", "C"}, t.keys()
assert t["B"]["initial_competence"] >= 0.99, t["B"]
assert abs(t["B"]["initial_cpg_weight"] - 0.40) < 0.005, t["B"]
assert t["A"]["initial_competence"] < 0.01 and t["A"]["initial_cpg_weight"] >= 0.89, t["A"]
assert t["B"]["prior_steps"] == 5000 and t["B"]["prior_sessions"] == 2, t["B"]
print("ab-demo: A, B and C as expected")
PY
# The server it started is stopped: nothing listens on its data folder any more.
# (/proc, not pgrep: a minbase Debian has no procps.)
for cmdline in /proc/[0-9]*/cmdline; do
  if tr '\0' ' ' <"$cmdline" 2>/dev/null | grep -q "flocke-server --data $work/flocke-data"; then
    echo "ab-demo left its server running" >&2
    exit 1
  fi
done
