#!/usr/bin/env bash
# bench/rogue-flood.sh [PHASE_S] [ROUNDS]: what a flood of another run's samples costs a training
# run's real workers. One `wingman launch` (DDQN, 2 workers x 4 envs, the small fixture scenario
# set of the fault tests); once it trains, phases of PHASE_S seconds (default 30), ROUNDS times
# (default 2), each round in this order:
#   none        nothing beside the run
#   foreign     wingman_rogue floods as fast as one process writes, from a participant in the other
#               run's DDS partition (what a second run on the domain does)
#   run         the same flood written into this run's partition, with the other run id in the
#               payload: what the learner would have to take and drop without partitions
#   cpu         a busy loop instead of the rogue (what any process on one of the CPUs costs)
# Prints per phase the real workers' transitions/s (ids 0 and 1, from the learner's counters in
# metrics.jsonl) and its ratio to the mean of the `none` phases; the learner's RSS at the end of
# each phase; and what the rogue handed over.
set -euo pipefail
PHASE_S="${1:-30}"
ROUNDS="${2:-2}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${WINGMAN_BUILD_DIR:-$ROOT/build}"
BIN="$BUILD_DIR/wingman"
ROGUE="$BUILD_DIR/wingman_rogue"
OUT="$(mktemp -d /tmp/wingman-rogue-flood-XXXX)"
DOMAIN=133
cat > "$OUT/bench.yaml" <<YAML
seed: 1
scenarios: {mode: library, train_per_place: 10, held_out: 30, held_out_map_per_place: 1, held_out_maps: ['city:seed=1001'], starts_per_setup: 5}
eval: {tiers: [], set: held_out, episodes: 30}
replay: {capacity: 50000, n_step: 1}
dashboard: {launch: false}
run: {dir: '$OUT', name: run}
transport: {domain_id: $DOMAIN}
train: {algo: ddqn, budget: 1000000000, learning_starts: 2000}
launch: {workers: 2, envs_per_worker: 4, eval_period_s: 1000000, target_success: 0, max_seconds: 0}
YAML
"$BIN" launch --config "$OUT/bench.yaml" > "$OUT/launch.out" 2>&1 &
LAUNCH=$!
trap 'kill -INT $LAUNCH 2>/dev/null || true; wait $LAUNCH 2>/dev/null || true' EXIT
METRICS="$OUT/run/metrics.jsonl"
# The real workers' transitions in the last learner record, and the learner's pid.
transitions() {
  python3 - "$METRICS" <<'PY'
import json, sys
last = None
for line in open(sys.argv[1]):
    try:
        j = json.loads(line)
    except ValueError:
        continue
    if j.get("type") == "learner":
        last = j
print(sum(w["transitions"] for w in last["inbox"]["workers"] if w["id"] in (0, 1)) if last else 0)
PY
}
until [ -f "$METRICS" ] && [ "$(transitions)" -gt 50000 ]; do sleep 2; done
RUN_ID="$(cat "$OUT/run/run_id")"
SHAPE="$(grep -oE 'mlp-v1 in=[0-9]+ .* actions=[0-9]+' "$OUT/run/logs/learner.log" | head -1)"
OBS_DIM="$(sed -E 's/.*in=([0-9]+).*/\1/' <<< "$SHAPE")"
ACTIONS="$(sed -E 's/.*actions=([0-9]+).*/\1/' <<< "$SHAPE")"
LEARNER="$(pgrep -f "wingman learner .*--run-id $RUN_ID" | head -1)"
echo "run $RUN_ID (obs_dim $OBS_DIM, $ACTIONS actions), learner pid $LEARNER; phases of $PHASE_S s; $OUT"
printf "%-8s %14s %8s %12s  %s\n" phase "transitions/s" ratio "learner MB" "rogue"
declare -a NONE_RATES=()
phase() {
  local name="$1" t0 t1 n0 n1 side="" rogue_out=""
  sleep 2  # one metrics period
  n0="$(transitions)"; t0="$(date +%s.%N)"
  case "$name" in
    none) sleep "$PHASE_S" ;;
    foreign|run)
      "$ROGUE" --domain "$DOMAIN" --run-id "$RUN_ID" --obs-dim "$OBS_DIM" --actions "$ACTIONS" \
        --attacks flood --flood 0 --flood-s "$PHASE_S" --flood-partition "$name" \
        > "$OUT/rogue-$name.out" 2>&1 || true
      rogue_out="$(python3 -c "import json,sys; j=json.loads(open('$OUT/rogue-$name.out').readline()); print('%d samples in %.0f s' % (j['sent'].get('flood_foreign_run',0), j['seconds'].get('flood_foreign_run',0)))" 2>/dev/null || echo '?')" ;;
    cpu) timeout "$PHASE_S" sh -c 'while :; do :; done' || true ;;
  esac
  sleep 2
  n1="$(transitions)"; t1="$(date +%s.%N)"
  local rate rss
  rate="$(python3 -c "print(($n1 - $n0) / ($t1 - $t0))")"
  rss="$(awk '/VmRSS/ {printf "%.0f", $2/1024}' "/proc/$LEARNER/status")"
  if [ "$name" = none ]; then NONE_RATES+=("$rate"); fi
  local base
  base="$(python3 -c "r=[${NONE_RATES[*]/%/,}]; print(sum(r)/len(r))")"
  printf "%-8s %14.0f %8.3f %12s  %s\n" "$name" "$rate" "$(python3 -c "print($rate / $base)")" "$rss" "$rogue_out"
}
for _ in $(seq "$ROUNDS"); do
  for p in none foreign run cpu; do phase "$p"; done
done
phase none
