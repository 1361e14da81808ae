#!/usr/bin/env bash
# Does the Pi's build of the brain compute what the x86-64 build computes? Runs
# flocke-command-trace (tests/core/command_trace.cpp) natively and, cross-built for aarch64,
# under qemu-aarch64 on the same brains over the same synthetic sensor stream, and compares
# the motor commands bit for bit. Exits 1 on any difference.
set -euo pipefail

usage() {
  cat <<'EOF'
Usage: deploy/check-aarch64-commands.sh [--aarch64-build DIR] [--native-build DIR]
                                        [--brain FILE] [--steps N] [--train-steps N]
                                        [--seed N] [--body-seed N] [--out DIR] [--jobs N]

Three brains, each run --steps control steps (default 1000) on the seeded synthetic body
by the native and by the aarch64 flocke-command-trace (under qemu-aarch64):
  fresh   a fresh default Freenove brain (--fresh-seed N; also checks that the brain is
          built alike from its seed)
  go2     a fresh default Go2 brain (the larger preset), same seed
  loaded  a brain file: --brain FILE, or else one trained here natively for --train-steps
          steps (default 5000) from --fresh-seed N and saved (an x86-64-made brain, as the
          server's training makes them)
For each it prints "identical" or the first differing step, how many steps differ and the
largest absolute difference of a command; whether the two brains saved after the run are
the same state (else the first field or tensor that differs, with both values); and the
mean compute time of Brain::step natively and under qemu. Either difference fails.

  --aarch64-build DIR  the cross build (default: build-aarch64 in the repository), made by
                       deploy/build-aarch64.sh --test; flocke-command-trace is built there
                       if needed
  --native-build DIR   a native build to take flocke-command-trace from (built there if
                       needed; either configuration). Default: DIR/native of the
                       aarch64 build, configured here with FLOCKE_WITH_MUJOCO=OFF
  --brain FILE         the brain file of the "loaded" case
  --steps N            steps per trace (default 1000)
  --train-steps N      steps of the native training that makes the loaded brain (default 5000)
  --seed N             fresh brain seed (default 1)
  --body-seed N        the synthetic body's seed, i.e. the sensor stream (default 1; the
                       training of the loaded brain always uses body seed 1)
  --out DIR            keep traces and brains here (default: a temporary folder, removed)
  --jobs N             build jobs (default: nproc)
  -h, --help           this text
Exit status: 0 identical, 1 a difference, 2 a usage or build error.
EOF
}

die() { echo "check-aarch64-commands: error: $*" >&2; exit 2; }
say() { echo "check-aarch64-commands: $*"; }

repo=$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)
cross="$repo/build-aarch64" native="" brain="" steps=1000 train_steps=5000 seed=1 body_seed=1
out=""
jobs=$(nproc)
number() { [[ $2 =~ ^[1-9][0-9]*$ ]] || die "$1 needs a positive number, not '$2'"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --aarch64-build) [ $# -ge 2 ] || die "--aarch64-build needs a folder"; cross=$2; shift 2 ;;
    --native-build) [ $# -ge 2 ] || die "--native-build needs a folder"; native=$2; shift 2 ;;
    --brain) [ $# -ge 2 ] || die "--brain needs a file"; brain=$2; shift 2 ;;
    --steps) [ $# -ge 2 ] || die "--steps needs a number"; number "$1" "$2"; steps=$2; shift 2 ;;
    --train-steps) [ $# -ge 2 ] || die "--train-steps needs a number"; number "$1" "$2"
                   train_steps=$2; shift 2 ;;
    --seed) [ $# -ge 2 ] || die "--seed needs a number"; number "$1" "$2"; seed=$2; shift 2 ;;
    --body-seed) [ $# -ge 2 ] || die "--body-seed needs a number"; number "$1" "$2"
                 body_seed=$2; shift 2 ;;
    --out) [ $# -ge 2 ] || die "--out needs a folder"; out=$2; shift 2 ;;
    --jobs) [ $# -ge 2 ] || die "--jobs needs a number"; number "$1" "$2"; jobs=$2; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
cross=$(realpath -m "$cross")
[ -n "$native" ] || native="$cross/native"
native=$(realpath -m "$native")
[ -z "$brain" ] || { [ -f "$brain" ] || die "no brain file $brain"; brain=$(realpath "$brain"); }
command -v qemu-aarch64 >/dev/null || die "no qemu-aarch64 (apt-get install qemu-user)"
[ -f "$cross/CMakeCache.txt" ] || die "no aarch64 build in $cross: run deploy/build-aarch64.sh --test"
grep -q '^FLOCKE_BUILD_TESTS:BOOL=ON' "$cross/CMakeCache.txt" \
  || die "$cross was configured without tests: run deploy/build-aarch64.sh --test"

# The two programs, each built if it is not up to date.
say "building flocke-command-trace for aarch64 in $cross"
cmake --build "$cross" -j "$jobs" --target flocke-command-trace >"$cross/command-trace.build.log" 2>&1 \
  || { tail -n 30 "$cross/command-trace.build.log" >&2; die "aarch64 build of flocke-command-trace failed"; }
if [ ! -f "$native/CMakeCache.txt" ]; then
  say "configuring a native build without MuJoCo in $native"
  mkdir -p "$native"
  cmake -S "$repo" -B "$native" -DCMAKE_BUILD_TYPE=Release -DFLOCKE_WITH_MUJOCO=OFF \
    -DFLOCKE_BUILD_TESTS=ON >"$native/configure.log" 2>&1 \
    || { cat "$native/configure.log" >&2; die "native configure failed (log: $native/configure.log)"; }
fi
say "building flocke-command-trace natively in $native"
cmake --build "$native" -j "$jobs" --target flocke-command-trace >"$native/command-trace.build.log" 2>&1 \
  || { tail -n 30 "$native/command-trace.build.log" >&2; die "native build of flocke-command-trace failed"; }
native_trace="$native/tests/core/flocke-command-trace"
cross_trace="$cross/tests/core/flocke-command-trace"
[ -x "$native_trace" ] || die "no $native_trace"
[ -x "$cross_trace" ] || die "no $cross_trace"
qemu=(qemu-aarch64)

if [ -n "$out" ]; then
  mkdir -p "$out"; work=$(realpath "$out")
else
  work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
fi

if [ -z "$brain" ]; then
  say "training the loaded case's brain natively: $train_steps steps from seed $seed"
  "$native_trace" --fresh-seed "$seed" --steps "$train_steps" --save "$work/trained.pb" \
    >/dev/null 2>"$work/train.err" || { cat "$work/train.err" >&2; die "native training failed"; }
  brain="$work/trained.pb"
fi

us_per_step() { sed -n 's/.*mean \([0-9.]*\) us per Brain::step.*/\1/p' "$1"; }

status=0
run_case() {
  local name=$1; shift
  "$native_trace" "$@" --steps "$steps" --body-seed "$body_seed" --save "$work/$name.native.pb" \
    >"$work/$name.native.txt" 2>"$work/$name.native.err" \
    || { cat "$work/$name.native.err" >&2; die "native flocke-command-trace failed ($name)"; }
  "${qemu[@]}" "$cross_trace" "$@" --steps "$steps" --body-seed "$body_seed" \
    --save "$work/$name.qemu.pb" \
    >"$work/$name.qemu.txt" 2>"$work/$name.qemu.err" \
    || { cat "$work/$name.qemu.err" >&2; die "flocke-command-trace under qemu failed ($name)"; }
  local verdict rc=0
  verdict=$("$native_trace" --compare "$work/$name.native.txt" "$work/$name.qemu.txt") || rc=$?
  [ "$rc" -le 1 ] || die "comparing the $name traces failed: $verdict"
  local state src=0
  state=$("$native_trace" --compare-states "$work/$name.native.pb" "$work/$name.qemu.pb") || src=$?
  [ "$src" -le 1 ] || die "comparing the $name brains failed: $state"
  [ "$src" -eq 0 ] || rc=1
  printf '%-6s (%s): %s; after the run: %s; Brain::step %s us native, %s us under qemu\n' \
    "$name" "$*" \
    "$verdict" "$state" "$(us_per_step "$work/$name.native.err")" \
    "$(us_per_step "$work/$name.qemu.err")"
  [ "$rc" -eq 0 ] || status=1
}

say "x86-64 against aarch64 under qemu, $steps steps on the synthetic body (seed $body_seed)"
run_case fresh --fresh-seed "$seed"
run_case go2 --body go2 --fresh-seed "$seed"
run_case loaded --brain "$brain"
if [ "$status" -eq 0 ]; then
  say "PASS: the aarch64 build computes the same motor commands and brain states bit for bit"
else
  say "FAIL: the aarch64 build computes differently (see above; traces and brains in $work)"
  [ -n "$out" ] || trap - EXIT
fi
exit "$status"
