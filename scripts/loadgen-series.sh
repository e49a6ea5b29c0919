#!/usr/bin/env bash
# The 300-robot target over TLS (plain TCP with --plain), run again and again: the p99 of one run depends on
# the minute it ran in (docs/benchmarks.md: this VM's host caps and shares
# its CPU time), so the target is judged over a series. Prints one line per
# run and how many met "0 dropped and p99 < 20 ms".
#   scripts/loadgen-series.sh [RUNS] [extra vlp-loadgen flags...]
# Needs a build (scripts/build.sh); runs on this machine, nothing else should.
# VLP_BUILD_DIR picks another build (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
runs=${1:-10}
shift || true
loadgen="${VLP_BUILD_DIR:-$root/build}/tools/loadgen/vlp-loadgen"
[ -x "$loadgen" ] || { echo "loadgen-series: $loadgen is missing; run scripts/build.sh first" >&2; exit 1; }
case "$runs" in ''|*[!0-9]*) echo "loadgen-series: RUNS must be a number, got '$runs'" >&2; exit 2;; esac

log=$(mktemp)
certs=$(mktemp -d)
trap 'rm -rf "$log" "$certs"' EXIT
# The spawned server's certificate and the robots' CA (ignored with --plain).
"$root/scripts/make-test-certificates.sh" "$certs" >/dev/null
met=0
transport=TLS
for a in "$@"; do [ "$a" = --plain ] && transport="plain TCP"; done
echo "loadgen-series: $runs runs over $transport at $(git -C "$root" rev-parse --short HEAD), $(date -u +%FT%TZ)"
for i in $(seq 1 "$runs"); do
  # Exit 3 is a finished run that dropped frames or lost a robot: a miss,
  # judged below like any other; anything else is a failure of the run.
  rc=0
  "$loadgen" --spawn-server --certificates "$certs" --robots 300 --rate-hz 30 --yaw-hz 100 --duration-s 20 "$@" \
    > "$log" 2>&1 || rc=$?
  if [ "$rc" != 0 ] && [ "$rc" != 3 ]; then
    echo "run $i: vlp-loadgen failed (exit $rc):"; tail -3 "$log"; continue
  fi
  dropped=$(sed -n 's/.*; dropped \([0-9]*\);.*/\1/p' "$log")
  failed=$(sed -n 's/^robots: .* connected, \([0-9]*\) failed).*/\1/p' "$log")
  p99=$(sed -n 's/^latency frame->answer: .* p99 \([0-9.]*\) ms, max \([0-9.]*\) ms.*/\1/p' "$log")
  max=$(sed -n 's/^latency frame->answer: .* max \([0-9.]*\) ms.*/\1/p' "$log")
  cpu=$(sed -n 's/^server pid [0-9]*: CPU \([0-9]*\)%.*/\1/p' "$log")
  lg=$(sed -n 's/^loadgen: CPU \([0-9]*\)%.*/\1/p' "$log")
  late=$(sed -n 's/^answers over [0-9.]* ms: \([0-9]*\) of .* in \([0-9]*\) bursts$/\1 late in \2 bursts/p' "$log")
  verdict=missed
  if [ "$dropped" = 0 ] && [ "$failed" = 0 ] && awk -v p="$p99" 'BEGIN { exit !(p < 20) }'; then verdict=met; met=$((met + 1)); fi
  echo "$(date -u +%T) run $i: dropped $dropped, robots failed $failed, p99 $p99 ms, max $max ms, server CPU $cpu %, loadgen CPU $lg %, $late: $verdict"
done
echo "loadgen-series: met in $met of $runs runs"
