#!/usr/bin/env bash
# Graceful overload (issue 13): the server's capacity in answers per second,
# and what it answers when twice that many frames arrive.
#   scripts/overload.sh [DURATION_S] [extra vlp-loadgen flags...]
# Runs vlp-loadgen over TLS (robots at 30 Hz, 100 Hz yaw, the server spawned on this
# machine, the load generator included, as the 300-robot target) at 300,
# 400, 500 and 600 robots; the capacity is the most answers per second of
# those runs. Then it runs 2 x capacity / 30 robots and prints their answers
# per second as a share of the capacity, the frames dropped (each one a
# FRAME_DROPPED the robot got), the frames neither answered nor dropped and
# the robots that failed. Target: at least 90 % of the capacity, every
# frame answered or dropped, no robot lost.
# Needs a build (scripts/build.sh); nothing else should run on the machine.
# VLP_BUILD_DIR picks another build (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
duration=${1:-15}
shift || true
case "$duration" in ''|*[!0-9]*) echo "overload: DURATION_S must be a number, got '$duration'" >&2; exit 2;; esac
loadgen="${VLP_BUILD_DIR:-$root/build}/tools/loadgen/vlp-loadgen"
[ -x "$loadgen" ] || { echo "overload: $loadgen is missing; run scripts/build.sh first" >&2; exit 1; }

log=$(mktemp)
certs=$(mktemp -d)
trap 'rm -rf "$log" "$certs"' EXIT
# Over TLS, as robots connect (plain TCP with --plain among the extra flags).
"$root/scripts/make-test-certificates.sh" "$certs" >/dev/null
transport=TLS
for a in "$@"; do [ "$a" = --plain ] && transport="plain TCP"; done
echo "overload: over $transport at $(git -C "$root" rev-parse --short HEAD), $(date -u +%FT%TZ), ${duration} s per run"
# Runs $1 robots; sets answers, dropped, unanswered, failed and prints a line.
run() {
  local rc=0
  "$loadgen" --spawn-server --certificates "$certs" --robots "$1" --rate-hz 30 --yaw-hz 100 --duration-s "$duration" \
    "${@:2}" >"$log" 2>&1 || rc=$?
  # Exit 3 is a finished run that dropped frames or lost a robot.
  if [ "$rc" != 0 ] && [ "$rc" != 3 ]; then
    echo "overload: vlp-loadgen failed (exit $rc):" >&2; tail -5 "$log" >&2; exit 1
  fi
  answers=$(sed -n 's/^answers per second \([0-9]*\) .*/\1/p' "$log")
  dropped=$(sed -n 's/.*; dropped \([0-9]*\);.*/\1/p' "$log")
  unanswered=$(sed -n 's/^frames neither answered nor dropped: \([0-9]*\)$/\1/p' "$log")
  failed=$(sed -n 's/^robots: .* connected, \([0-9]*\) failed).*/\1/p' "$log")
  local sent p50 p99 cpu lg
  sent=$(sed -n 's/^frames sent \([0-9]*\);.*/\1/p' "$log")
  p50=$(sed -n 's/^latency frame->answer: p50 \([0-9.]*\) ms.*/\1/p' "$log")
  p99=$(sed -n 's/^latency frame->answer: .* p99 \([0-9.]*\) ms.*/\1/p' "$log")
  cpu=$(sed -n 's/^server pid [0-9]*: CPU \([0-9]*\)%.*/\1/p' "$log")
  lg=$(sed -n 's/^loadgen: CPU \([0-9]*\)%.*/\1/p' "$log")
  echo "$(date -u +%T) $1 robots ($(($1 * 30)) frames/s offered): answers $answers/s; frames sent $sent, dropped $dropped, neither $unanswered; robots failed $failed; latency p50 $p50 ms, p99 $p99 ms; server CPU $cpu %, loadgen CPU $lg %"
}

capacity=0
for robots in 300 400 500 600; do
  run "$robots" "$@"
  [ "$answers" -gt "$capacity" ] && capacity=$answers
done
double=$(( (2 * capacity + 29) / 30 ))
echo "capacity: $capacity answers/s; twice that offered: $double robots"
run "$double" "$@"
share=$(awk -v a="$answers" -v c="$capacity" 'BEGIN { printf "%.1f", 100 * a / c }')
verdict=missed
if awk -v s="$share" 'BEGIN { exit !(s >= 90) }' && [ "$unanswered" = 0 ] && [ "$failed" = 0 ]; then verdict=met; fi
echo "overload: at twice the capacity $answers answers/s = $share % of $capacity; dropped $dropped (each answered FRAME_DROPPED), neither answered nor dropped $unanswered, robots failed $failed: $verdict"
