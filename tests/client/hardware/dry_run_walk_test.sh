#!/bin/sh
# A dry run of a 10-second walk (500 steps at 50 Hz, run as fast as possible) prints one
# line of twelve servo angles per step, every one within the kit's 18-162 degrees, the
# thigh swinging (a gait, not a pose) and the stand pose at the end.
set -eu
robot="$1"
shift  # the rest: the emulator that runs it (qemu in the aarch64 build), or nothing
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$@" "$robot" --backend hardware --dry-run --offline "$dir/offline" --steps 500 --rate 0 \
  -q >"$dir/out" 2>"$dir/err" || { cat "$dir/err"; exit 1; }
awk '
  /dry run step/ {
    lines++; last = $0
    for (i = 1; i <= NF; i++) if ($i ~ /^[0-9]+:[0-9.]+$/) {
      split($i, kv, ":"); n++; deg = kv[2] + 0
      if (deg < 18 || deg > 162) { print "out of the kit limits: " $0; bad = 1 }
      if (!(kv[1] in lo) || deg < lo[kv[1]]) lo[kv[1]] = deg
      if (!(kv[1] in hi) || deg > hi[kv[1]]) hi[kv[1]] = deg
    }
  }
  END {
    if (lines < 500 || n != 12 * lines) { print "expected >= 500 lines of 12 angles, got " lines " lines, " n " angles"; bad = 1 }
    # A walk, not a pose: the front-left thigh (channel 3) swings by more than 5 degrees.
    if (hi[3] - lo[3] < 5) { print "channel 3 swings only " hi[3] - lo[3] " degrees"; bad = 1 }
    # The session ends in the kit'"'"'s stand pose.
    if (last !~ / 2:91\.0 3:128\.0 4:84\.0 .* 9:52\.0 10:89\.0 11:96\.0 12:52\.0 13:89\.0$/) { print "not the stand pose at the end: " last; bad = 1 }
    if (!bad) print lines " dry-run lines, " n " servo angles within 18-162 degrees, thigh swing " hi[3] - lo[3] " degrees, stand at the end"
    exit bad
  }' "$dir/err"
