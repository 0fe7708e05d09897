#!/usr/bin/env bash
# bench/inproc_vs_dds.sh [ALGO] [BUDGET] [SEEDS...]: the same learner and worker code in one process
# (`wingman train --transport inproc`) and over DDS (`wingman launch`, 2 worker processes x 8
# envs), same seeds, same budget, the small fixture scenario set of the learning tests. Prints one
# line per run (held-out success on 30 starts) and the mean and standard deviation of each mode.
# PPO's batch is the same in both modes: 16 envs x 128 steps (one segment of 16 envs in process,
# the two workers' segments of 8 envs over DDS).
set -euo pipefail
ALGO="${1:-ppo}"
BUDGET="${2:-500000}"
shift $(( $# > 2 ? 2 : $# )) || true
SEEDS=("${@:-1 2 3}")
read -r -a SEEDS <<< "${SEEDS[*]}"
BUILD_DIR="${WINGMAN_BUILD_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/build}"
BIN="$BUILD_DIR/wingman"
OUT="$(mktemp -d /tmp/wingman-inproc-vs-dds-XXXX)"
SMALL=(--set scenarios.mode=library --set eval.tiers=[] --set scenarios.train_per_place=10 --set scenarios.held_out=30
       --set scenarios.held_out_map_per_place=1 "--set=scenarios.held_out_maps=[city:seed=1001]"
       --set scenarios.starts_per_setup=5 --set eval.set=held_out --set eval.episodes=30
       --set run.dir="$OUT" --set replay.n_step=1 --set replay.capacity=200000)
case "$ALGO" in
  ppo) ALGO_SET=(--set ppo.learning_rate=0.0005) ;;
  ddqn) ALGO_SET=(--set dqn.reward_scale=0.01 --set train.replay_ratio=0.25
                  --set train.learning_starts=2000) ;;
  *) ALGO_SET=() ;;
esac
declare -A RATES
for seed in "${SEEDS[@]}"; do
  "$BIN" train --algo "$ALGO" --transport inproc --budget "$BUDGET" --envs 16 --set seed="$seed" \
    "${SMALL[@]}" "${ALGO_SET[@]}" --set run.name="inproc-$seed" > "$OUT/inproc-$seed.log" 2>&1
  "$BIN" launch --algo "$ALGO" --workers 2 --envs-per-worker 8 --set seed="$seed" \
    --set train.budget="$BUDGET" --set ppo.segments_per_update=2 --set launch.target_success=0 \
    --set launch.eval_period_s=1000000 --set transport.domain_id=$((120 + seed)) \
    "${SMALL[@]}" "${ALGO_SET[@]}" --set run.name="dds-$seed" > "$OUT/dds-$seed.log" 2>&1
  for mode in inproc dds; do
    rate=$(python3 -c "import json,sys; print(json.load(open('$OUT/$mode-$seed/summary.json'))['final_eval']['success_rate'])")
    RATES[$mode]+="$rate "
    echo "$ALGO $mode seed $seed budget $BUDGET: held-out success $rate"
  done
done
for mode in inproc dds; do
  python3 -c "
import statistics as s; r=[float(x) for x in '${RATES[$mode]}'.split()]
print('$mode: mean %.3f, sd %.3f over %d seeds' % (s.mean(r), s.stdev(r) if len(r) > 1 else 0, len(r)))"
done
echo "run folders in $OUT"
