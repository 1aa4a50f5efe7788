#!/usr/bin/env bash
# Train BPS, RPS and the trajectory predictor, then export them to public/models/.
# Every stage resumes from ~/.cache/danceanyway/runs/$RUN/<stage>/ckpt.pt, so running
# this again after a kill continues where it stopped (a finished stage is skipped).
#
#   bash scripts/train_all.sh                       # the shipped config (cpu-lively-bd32), stages one after another
#   PARALLEL=1 bash scripts/train_all.sh            # RPS alongside BPS → traj (2 processes)
#   CONFIG=paper RUN=paper bash scripts/train_all.sh
#   CONFIG=tiny DATA=/tmp/synthetic OUT=/tmp/models bash scripts/train_all.sh   # a smoke run
#   TRAJ_AR=1 ABLATIONS=1 bash scripts/train_all.sh   # also the comparison and ablation runs
#   nohup bash scripts/train_all.sh > ~/.cache/danceanyway/train_all.log 2>&1 &
#
# The three stages are independent during training (RPS takes the ground-truth beat
# poses in X, as the paper), so PARALLEL=1 only changes the wall-clock time; with
# loss.rps_bps_keys RPS trains on BPS's poses too and starts once BPS is done.
set -euo pipefail
cd "$(dirname "$0")/.."
CONFIG="${CONFIG:-cpu-lively-bd32}"  # the shipped set's; cpu-lively-bdadv and cpu-lively-dar = the sets shipped before it (same RPS and traj)
RUN="${RUN:-$CONFIG}"
DATA="${DATA:-$HOME/.cache/danceanyway/dataset}"
THREADS="${THREADS:-1}"
PY="${PY:-.venv/bin/python}"
OUT="${OUT:-public/models}"
# The engine's switches the shipped set carries in spec.json (export --help): the tempo warp at
# the train split's median tempo. ENGINE_SWITCHES= exports the networks alone.
ENGINE_SWITCHES="${ENGINE_SWITCHES---tempo-warp}"
export PYTHONPATH="$PWD/models${PYTHONPATH:+:$PYTHONPATH}"

# SIGTERM/SIGINT to this script reach the training processes, which checkpoint and exit.
trap 'kill -TERM $(jobs -p) 2>/dev/null || true' TERM INT
train() {  # in the background: this shell's trap can then forward signals to it
  "$PY" -m danceanyway.train --stage "$1" --config "$CONFIG" --run-name "$RUN" --data "$DATA" --threads "$THREADS" &
}
stage() {
  train "$1"
  wait $!
}

# A config whose RPS trains on BPS's key poses (loss.rps_bps_keys) needs BPS trained first.
BPS_KEYS="$("$PY" -c "from danceanyway.train.configs import preset; print(int(preset('$CONFIG').loss.rps_bps_keys > 0))")"
if [ "${PARALLEL:-0}" = "1" ] && [ "$BPS_KEYS" = "1" ]; then
  stage bps
  train rps
  rps_pid=$!
  stage traj
  wait "$rps_pid"
elif [ "${PARALLEL:-0}" = "1" ]; then
  train rps
  rps_pid=$!
  stage bps
  stage traj
  wait "$rps_pid"
else
  stage bps
  stage rps
  stage traj
fi
"$PY" -m danceanyway.export --run-name "$RUN" --data "$DATA" --out "$OUT" $ENGINE_SWITCHES
echo "train_all: exported run $RUN to $OUT"

# TRAJ_AR=1: the paper's autoregressive trajectory decoder too, for the model card's comparison.
if [ "${TRAJ_AR:-0}" = "1" ]; then
  stage traj_ar
  "$PY" -m danceanyway.train.compare_traj --run-name "$RUN" --data "$DATA"
fi
# ABLATIONS=1: retrain RPS as − BPS, − RTC, − rand. (all three side by side, like the full
# model's RPS) and export each with the main run's BPS and traj for the evaluation:
# models/eval/ablations/<variant>/ (committed, so `npm run eval` on a fresh clone has them).
if [ "${ABLATIONS:-0}" = "1" ]; then
  for variant in no-bps no-rtc no-rand; do
    "$PY" -m danceanyway.train --stage rps --config "$CONFIG" --run-name "$RUN-$variant" --ablation "$variant" \
      --set "loss.rps_bps_keys_run=$RUN" --data "$DATA" --threads "$THREADS" &
  done
  wait
  for variant in no-bps no-rtc no-rand; do
    "$PY" -m danceanyway.export --run-name "$RUN" --rps-run "$RUN-$variant" --data "$DATA" $ENGINE_SWITCHES \
      --out "models/eval/ablations/$variant"
  done
fi
