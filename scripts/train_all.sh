#!/usr/bin/env bash
# Train BPS, RPS and the trajectory predictor, then export them to public/models/.
# Every stage resumes from ~/.cache/danceanyway/runs/$RUN/<stage>/ckpt.pt, so running
# this again after a kill continues where it stopped (a finished stage is skipped).
#
#   bash scripts/train_all.sh                       # CPU config, stages one after another
#   PARALLEL=1 bash scripts/train_all.sh            # RPS alongside BPS → traj (2 processes)
#   CONFIG=paper RUN=paper bash scripts/train_all.sh
#   CONFIG=tiny DATA=/tmp/synthetic OUT=/tmp/models bash scripts/train_all.sh   # a smoke run
#   nohup bash scripts/train_all.sh > ~/.cache/danceanyway/train_all.log 2>&1 &
#
# The three stages are independent during training (RPS takes the ground-truth beat
# poses in X, as the paper), so PARALLEL=1 only changes the wall-clock time.
set -euo pipefail
cd "$(dirname "$0")/.."
CONFIG="${CONFIG:-cpu}"
RUN="${RUN:-$CONFIG}"
DATA="${DATA:-$HOME/.cache/danceanyway/dataset}"
THREADS="${THREADS:-1}"
PY="${PY:-.venv/bin/python}"
OUT="${OUT:-public/models}"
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

if [ "${PARALLEL:-0}" = "1" ]; then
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
"$PY" -m danceanyway.export --run-name "$RUN" --data "$DATA" --out "$OUT"
echo "train_all: exported run $RUN to $OUT"
