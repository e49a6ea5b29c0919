#!/usr/bin/env bash
# The calibration evaluation of docs/calibration.md (issue 4's targets):
# simulates the standard survey (8 LEDs, 1.5-5 kHz, 29 us line time, SLAM
# noise 1.5 cm / 0.5 degrees), surveys it with `vlp-admin calibrate` in both
# placement modes, and compares each map with the simulator's reference map.
#   scripts/eval-calibration.sh [BUILD_DIR] [OUT_DIR] [SEED...]
# Defaults: build-calib, /tmp/vlp-eval-calibration, seed 1. Prints the
# comparison reports; the pictures land in OUT_DIR.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build-calib}
out=${2:-/tmp/vlp-eval-calibration}
shift $(( $# >= 2 ? 2 : $# )) || true
seeds=("$@")
[ ${#seeds[@]} -eq 0 ] && seeds=(1)

sim="$build/sim/vlp-sim"
admin="$build/admin/vlp-admin"
for tool in "$sim" "$admin"; do
  if [ ! -x "$tool" ]; then
    echo "eval-calibration: $tool is missing; build it: ninja -C $build vlp-sim vlp-admin" >&2
    exit 2
  fi
done
mkdir -p "$out"

for seed in "${seeds[@]}"; do
  survey="$out/survey-seed$seed"
  if [ ! -f "$survey/slam.csv" ]; then
    "$sim" --scenario survey --out "$survey" --seed "$seed" --overwrite --quiet
  fi
  echo "=== seed $seed: LED diameter known (each LED's height estimated) ==="
  "$admin" calibrate "$survey" -o "$out/map-seed$seed-diameter.json" --led-diameter-m 0.15 \
    --compare "$survey/reference-map.json" --picture "$out/survey-seed$seed-diameter.png" --quiet
  echo
  echo "=== seed $seed: ceiling height known (2.73 m; LEDs really hang at 2.73-2.77 m) ==="
  "$admin" calibrate "$survey" -o "$out/map-seed$seed-height.json" --ceiling-height-m 2.73 \
    --compare "$survey/reference-map.json" --picture "$out/survey-seed$seed-height.png" --quiet
  echo
done
