#!/usr/bin/env bash
# What hostile clients can hold of a flocke-server (issue 23), each pattern on a fresh
# server (run_load.sh starts it): its RSS before, at the peak and after the pattern's
# connections close (flocke-hostile), then one robot's ingest with and without silent
# watchers of its session (flocke-load). It measures; it asserts nothing, and exits
# non-zero only when a run could not be made.
#
#   tests/load/run_hostile.sh [--build DIR] [--server-bin F] [--short]
#
# --server-bin measures another server binary (an older build, say) with the same clients.
# --short is the ctest form: every pattern, a tenth of the size.
set -u

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$here/../../build"
server_bin=""
short=0
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --server-bin) server_bin="$2"; shift 2 ;;
    --short) short=1; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    *) echo "run_hostile.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
: "${server_bin:=$build/bin/flocke-server}"
hostile="$build/bin/flocke-hostile"
load="$build/bin/flocke-load"

if [ "$short" = 1 ]; then
  connections=100 requests=15 frames=5000 pings=200000 watchers=20 seconds=5
else
  connections=1000 requests=150 frames=20000 pings=2000000 watchers=200 seconds=20
fi

status=0
run() {  # run_load.sh with a client and its options
  local bin="$1"; shift
  if ! "$here/run_load.sh" --server-bin "$server_bin" --load-bin "$bin" -- "$@" 2>/dev/null; then
    echo "run_hostile.sh: the run '$*' failed" >&2
    status=1
  fi
}

echo "== server memory (VmRSS) under hostile patterns: $server_bin"
run "$hostile" headers --connections "$connections" --announce 67108863 --hold 5 --settle 3
run "$hostile" headers --connections "$connections" --announce 4096 --hold 5 --settle 3
run "$hostile" read-frames --connections 1 --requests "$requests" --frames "$frames" --hold 5 --settle 3
run "$hostile" read-frames --connections "$requests" --requests 1 --frames "$frames" --hold 5 --settle 3
run "$hostile" pings --pings "$pings" --settle 3

echo "== one robot's ingest (10,000 frames/s offered, batches of 100), with and without $watchers silent watchers"
for w in 0 "$watchers"; do
  run "$load" --robots 1 --rate-hz 10000 --batch-frames 100 --window 8 --seconds "$seconds" \
    --silent-watchers "$w" --check
done
if [ "$short" = 0 ]; then
  echo "== four robots near the server's ceiling (40,000 frames/s offered), with and without $watchers silent watchers"
  for w in 0 "$watchers"; do
    run "$load" --robots 4 --rate-hz 10000 --batch-frames 100 --window 8 --seconds "$seconds" \
      --silent-watchers "$w" --check
  done
fi
exit "$status"
