#!/usr/bin/env bash
# Builds the libFuzzer targets in a clang build of their own (the main build is GCC and
# stays untouched) and runs each for N seconds on a fresh copy of its seed corpus, one
# after the other. Prints executions, exec/s and corpus size; exits 1 if any target
# crashed (the input is kept under <build-dir>/fuzz-artifacts/ and shown in hex), 77 if
# clang or libFuzzer is missing (ctest counts that as skipped).
#
#   tests/fuzz/run_fuzz.sh [--seconds N] [--build-dir DIR] [--jobs N] [--target NAME] [--out DIR]
#                          [--parallel]
# --out DIR keeps each target's libFuzzer log and final corpus there (DIR/<target>.log,
# DIR/<target>/); --target (repeatable) runs those targets only; --parallel runs them at
# the same time instead of one after the other (give it as many as there are cores).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
seconds=30
build_dir=$root/build-fuzz
jobs=2
targets=(fuzz_frame_decoder fuzz_request_dispatcher fuzz_frame_appends fuzz_http_api)
out=
parallel=0
chosen=()

usage() { sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --build-dir) build_dir=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --target) chosen+=("$2"); shift 2 ;;
    --out) out=$2; shift 2 ;;
    --parallel) parallel=1; shift ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run_fuzz.sh: unknown argument '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
[[ $seconds =~ ^[0-9]+$ && $seconds -gt 0 ]] || { echo "run_fuzz.sh: --seconds takes a positive integer" >&2; exit 2; }
[[ ${#chosen[@]} -gt 0 ]] && targets=("${chosen[@]}")
build_dir=$(mkdir -p "$build_dir" && cd "$build_dir" && pwd)
# Never reconfigure someone's GCC build: only an empty folder or a fuzz build will do.
if [[ -f $build_dir/CMakeCache.txt ]] && ! grep -q '^FLOCKE_FUZZ:[A-Z]*=ON' "$build_dir/CMakeCache.txt"; then
  echo "run_fuzz.sh: $build_dir is a build without FLOCKE_FUZZ; pick another --build-dir" >&2
  exit 2
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/flocke-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT

# libFuzzer ships in libclang-rt-14-dev, not in clang itself: check both before building.
if ! command -v clang++ >/dev/null ||
   ! printf 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }\n' |
     clang++ -x c++ -fsanitize=fuzzer,address - -o "$work/probe" 2>/dev/null; then
  echo "run_fuzz.sh: clang++ with libFuzzer is missing (apt-get install clang libclang-rt-14-dev); skipped"
  exit 77
fi

echo "== configure $build_dir (clang, ASan + libFuzzer)"
CC=clang CXX=clang++ cmake -S "$root" -B "$build_dir" -DFLOCKE_FUZZ=ON -DFLOCKE_BUILD_TESTS=ON \
  -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS="-fsanitize=address,fuzzer-no-link -g -O1" \
  >"$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
echo "== build ${targets[*]}"
nice -n 10 cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}" >"$work/build.log" 2>&1 ||
  { tail -n 60 "$work/build.log"; exit 1; }

# One target's run and its report; a crash leaves $work/$target.crashed.
run_target() {
  local target=$1
  local corpus=$work/corpus/$target
  local artifacts=$build_dir/fuzz-artifacts/$target
  mkdir -p "$corpus" "$artifacts" "$work/tmp-$target"
  cp "$root/tests/fuzz/corpus/$target"/* "$corpus"/ 2>/dev/null || true
  local seeds
  seeds=$(ls "$corpus" | wc -l)
  echo "== $target: $seconds s from $seeds seeds"
  # TMPDIR: where the store-backed targets keep their store; removed with $work.
  local status=0
  (cd "$work" && TMPDIR="$work/tmp-$target" nice -n 10 "$build_dir/tests/fuzz/$target" \
     -max_total_time="$seconds" -timeout=10 -print_final_stats=1 \
     -artifact_prefix="$artifacts/" "$corpus") >"$work/$target.log" 2>&1 || status=$?
  local runs rate rss cov units bytes
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/$target.log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/$target.log")
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$work/$target.log")
  cov=$(sed -n 's/^#[0-9]*[[:space:]]*DONE[[:space:]]*cov: \([0-9]*\) ft: \([0-9]*\).*/\1 edges, \2 features/p' "$work/$target.log")
  units=$(ls "$corpus" | wc -l)
  bytes=$(du -sb "$corpus" | cut -f1)
  if [[ $status -eq 0 ]]; then
    echo "$target: ok, ${runs:-?} executions, ${rate:-?} exec/s, corpus $units inputs" \
         "($bytes bytes, $((units - seeds)) new), ${cov:-? edges}, peak RSS ${rss:-?} MB"
  else
    touch "$work/$target.crashed"
    echo "$target: CRASHED (exit $status) after ${runs:-?} executions"
    # The report: our own message, if any, through the sanitizer's SUMMARY line.
    sed -n '/^fuzz_[a-z_]*: \|==ERROR\|^==[0-9]*== ERROR/,/^SUMMARY/p' "$work/$target.log" |
      head -n 100 | grep . || tail -n 60 "$work/$target.log"
    for input in $(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$work/$target.log"); do
      echo "input $input ($(stat -c %s "$input") bytes):"
      od -An -tx1 -v "$input" | head -n 40
    done
  fi
  if [[ -n $out ]]; then
    mkdir -p "$out/$target"
    cp "$work/$target.log" "$out/"
    cp "$corpus"/* "$out/$target/" 2>/dev/null || true
  fi
}

if [[ $parallel -eq 1 ]]; then
  for target in "${targets[@]}"; do run_target "$target" >"$work/$target.report" 2>&1 & done
  wait
  for target in "${targets[@]}"; do cat "$work/$target.report"; done
else
  for target in "${targets[@]}"; do run_target "$target"; done
fi
crashed=()
for target in "${targets[@]}"; do
  [[ -e $work/$target.crashed ]] && crashed+=("$target")
done

if [[ ${#crashed[@]} -gt 0 ]]; then
  echo "crashed: ${crashed[*]}"
  exit 1
fi
echo "no crashes"
