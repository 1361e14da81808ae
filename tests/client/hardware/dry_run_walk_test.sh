#!/bin/sh
# A dry run of a 10-second walk (500 steps at 50 Hz, run as fast as possible) prints one
# line of twelve servo angles per step, every one within the kit's 18-162 degrees.
set -eu
robot="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$robot" --backend hardware --dry-run --offline "$dir/offline" --steps 500 --rate 0 \
  -q >"$dir/out" 2>"$dir/err" || { cat "$dir/err"; exit 1; }
awk '
  /dry run step/ {
    lines++
    for (i = 1; i <= NF; i++) if ($i ~ /^[0-9]+:[0-9.]+$/) {
      split($i, kv, ":"); n++
      if (kv[2] + 0 < 18 || kv[2] + 0 > 162) { print "out of the kit limits: " $0; bad = 1 }
    }
  }
  END {
    if (lines < 500 || n != 12 * lines) { print "expected >= 500 lines of 12 angles, got " lines " lines, " n " angles"; bad = 1 }
    if (!bad) print lines " dry-run lines, " n " servo angles, all within 18-162 degrees"
    exit bad
  }' "$dir/err"
