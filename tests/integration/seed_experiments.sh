#!/usr/bin/env bash
# The full seed experiments of issues 3, 13 and 15 (minutes, not part of ctest): every experiment over
# several seeds, one JSON summary per run; the control arms (--without) switch off the
# mechanism an experiment is about. Usage: tests/integration/seed_experiments.sh [build-dir]
set -euo pipefail
build=${1:-build}
train="$build/bin/flocke-train"
drift=$(mktemp --suffix=.json)
brains=$(mktemp -d)  # trained brains for the continuation arms
trap 'rm -f "$drift"; rm -rf "$brains"' EXIT
cat > "$drift" <<'JSON'
{"yaw_drift": {"rate_deg_per_s": -1.5, "noise_std_deg_per_s": 0.5, "accelerates_under_load": true, "max_rate_deg_per_s": 2.0},
 "roll_bias": {"mean_deg": -1.8, "noise_std_deg": 0.3}}
JSON
run_seeds() {  # seed count, name, then flocke-train arguments
  local seeds=$1 name=$2; shift 2
  for seed in $(seq 1 "$seeds"); do
    echo "$name seed $seed $("$train" --json --seed "$seed" "$@")"
  done
}
run() { run_seeds 3 "$@"; }
run flat-sine-50k        --scene flat  --steps 50000 --cpg sine --gait \
  --gait-window 1000:5000 --gait-window 35000:49000  # issue 13: actor_share, Table 6 windows
run flat-50k-without-actor --scene flat --steps 50000 --without actor  # control arm: competence stays 0
run flat-50k-without-r-stdp --scene flat --steps 50000 --without r-stdp  # control arm (from fresh)
# Issue 13: each learning part on a trained brain (50k steps on the scene, then 10k more).
run_trained() {  # name, body, scene, then --without arguments of the continuation (or none)
  local name=$1 body=$2 scene=$3; shift 3
  for seed in 1 2 3; do
    local brain="$brains/$body-$scene-$seed.brain"
    [ -f "$brain" ] || "$train" --body "$body" --scene "$scene" --seed "$seed" --steps 50000 \
      --save "$brain" >/dev/null
    echo "$name seed $seed $("$train" --json --body "$body" --scene "$scene" --seed "$seed" \
      --steps 10000 --brain "$brain" "$@" 2>/dev/null)"
  done
}
run_trained trained-flat-10k freenove flat
run_trained trained-flat-10k-without-actor freenove flat --without actor
run_trained trained-flat-10k-without-cerebellum freenove flat --without cerebellum
run_trained trained-hills-go2-10k go2 hills
run_trained trained-hills-go2-10k-without-cerebellum go2 hills --without cerebellum
run flat-go2-50k          --scene flat  --steps 50000 --body go2  # issue 13: actor_share on the Go2
# Issue 13: the seed's Go2 ablation (Paper 2 Table 7) is 10 seeds x 50k on hills; each seed
# draws its own hills, the same for both arms.
run_seeds 10 hills-go2-50k          --scene hills --steps 50000 --body go2
run_seeds 10 hills-go2-50k-cpg-only --scene hills --steps 50000 --body go2 --without network
run hills-freenove-50k   --scene hills --steps 50000
run flat-mogli-50k       --scene flat  --steps 50000 --cpg mogli --gait
# The reference's courses (issue 3): the wall head-on, the lamps ahead.
run wall-20k             --scene wall  --steps 20000 --course reference
run wall-20k-reflex-only --scene wall  --steps 20000 --course reference --without avoidance-learning  # control arm
run light-33k            --scene light --steps 33000 --course reference
run light-33k-blind      --scene light --steps 33000 --course reference --without phototaxis run-and-tumble  # control arm
run light-behind-33k     --scene light --steps 33000 --course reference --light-bearing 135  # first lamp behind, to the left
run light-behind-33k-blind --scene light --steps 33000 --course reference --light-bearing 135 --without phototaxis run-and-tumble
run light-drift-33k      --scene light --steps 33000 --course reference --drift "$drift"
run light-drift-33k-blind --scene light --steps 33000 --course reference --drift "$drift" --without phototaxis run-and-tumble
# Issue 15: the seeded courses, 10 seeds, each arm on the same course.
run10() { run_seeds 10 "$@"; }
run10 light-seeded-80k              --scene light --steps 80000
run10 light-seeded-80k-blind        --scene light --steps 80000 --without phototaxis run-and-tumble  # control arm
run10 light-seeded-80k-no-tumble    --scene light --steps 80000 --without run-and-tumble  # control arm
run10 light-seeded-80k-tumble-only  --scene light --steps 80000 --without phototaxis      # what tumbling does alone
run10 wall-seeded-100k              --scene wall  --steps 100000
run10 wall-seeded-100k-reflex-only  --scene wall  --steps 100000 --without avoidance-learning  # control arm
run10 wall-seeded-100k-fixed-gait   --scene wall  --steps 100000 --without r-stdp  # the gait's own learning off
# Ball contact as MuJoCo sees it (issue 15), with its control arm.
run ball-freenove-100k   --scene ball  --steps 100000
run ball-freenove-100k-without-vor --scene ball --steps 100000 --without vor
run ball-go2-100k        --scene ball  --steps 100000 --body go2
run ball-go2-100k-without-vor --scene ball --steps 100000 --body go2 --without vor
"$train" --bench --steps 20000
