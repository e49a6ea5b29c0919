#!/usr/bin/env bash
# Answers that do not depend on arrival timing (issue 12; the rule is in
# docs/server.md): each recording is replayed offline once with vlp-replay,
# then streamed through the SDK to a fresh vlp-server with `vlp-admin replay`
# N times at full speed (--fast), once at the real rate (--rate 1) and once
# at full speed with samples not held on board (--sample-hold-ms 0) and once
# at full speed through vlp-netcut, which cuts the robot's connection every
# 300 ms (at most 3 times; the SDK reconnects and the server continues the
# session: docs/server.md, "A reconnect continues the session"); each
# server run is compared with the offline answers by vlp-compare (same
# source and LEDs, position within 1 mm, yaw within 0.01 deg). One more run
# per recording goes at --rate 4 while the server is killed (-9) 5 s in and
# restarted on the same port 1 s later (the SDK reconnects and writes the
# unanswered frames again); the new session starts from the robot's
# self-calibration as last stored (mount tilt, yaw bias: docs/server.md; up
# to ~1 s older than the offline run's at that frame), so that run is held
# to every frame answered with the same source and LEDs and positions within
# 10 mm, and counted apart.
#
#   scripts/determinism.sh [-n N] [--no-rate-1] RECORDING...
#   (no RECORDING: every folder of ../shared/regressions that has map.json)
#
# Prints one line per run and a summary; exit 0 when every run agrees.
# Uses the build in $VLP_BUILD_DIR (default build/); builds nothing.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${VLP_BUILD_DIR:-"$root/build"}
runs=20
rate_1=1
recordings=()
while [ $# -gt 0 ]; do
  case "$1" in
    -n) runs=$2; shift 2 ;;
    --no-rate-1) rate_1=0; shift ;;
    -*) echo "determinism.sh: unknown option '$1'" >&2; exit 2 ;;
    *) recordings+=("$1"); shift ;;
  esac
done
if [ ${#recordings[@]} -eq 0 ]; then
  for d in "$root"/../shared/regressions/*/; do [ -f "$d/map.json" ] && recordings+=("${d%/}"); done
fi
[ ${#recordings[@]} -gt 0 ] || { echo "determinism.sh: no recordings given or found" >&2; exit 2; }
for b in server/vlp-server admin/vlp-admin tools/replay/vlp-replay tools/compare/vlp-compare tools/netcut/vlp-netcut; do
  [ -x "$build/$b" ] || { echo "determinism.sh: $build/$b is not built" >&2; exit 2; }
done

work=$(mktemp -d)
server_pid=""
cleanup() {
  # The server restarted by restart_server_soon is not this shell's child:
  # wait cannot reap it (and fails), so it is waited for by polling.
  if [ -n "$server_pid" ]; then
    kill "$server_pid" 2>/dev/null || true
    for _ in $(seq 1 100); do kill -0 "$server_pid" 2>/dev/null || break; sleep 0.1; done
  fi
  rm -rf "$work"
}
trap cleanup EXIT

# A bootstrap admin token made for this run; the server-admin and robot
# credentials are made from it, as an operator would (docs/admin-cli.md).
bootstrap_token=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')
# The server speaks TLS 1.3 with a test certificate made for this run;
# vlp-admin (and the SDK in its replay) verify it against the test CA,
# through vlp-netcut too (it relays bytes).
"$root/scripts/make-test-certificates.sh" "$work/certs" >/dev/null
export VLP_CA_FILE="$work/certs/ca.pem"
# Prints the first match of sed script $1 in file $2 within 10 s; fails if none.
first_match() {
  local found=""
  for _ in $(seq 1 100); do
    found=$(sed -n "$1" "$2" | head -n 1)
    [ -n "$found" ] && { echo "$found"; return 0; }
    sleep 0.1
  done
  return 1
}
# Starts vlp-server on port $1 (0: any) and sets server_pid and server.
start_server() {
  : >"$work/server.log"
  "$build/server/vlp-server" --database "$work/maps.db" --port "$1" --http-port 0 \
    --admin-token "$bootstrap_token" --log-level warn \
    --tls-certificate-file "$work/certs/server.pem" --tls-private-key-file "$work/certs/server.key" \
    >"$work/server.log" 2>&1 &
  server_pid=$!
  local endpoint
  endpoint=$(first_match 's/^listening on \([^ ]*\).*/\1/p' "$work/server.log") ||
    { echo "determinism.sh: vlp-server did not start" >&2; cat "$work/server.log" >&2; exit 1; }
  server="127.0.0.1:${endpoint##*:}"
}
start_server 0
admin_token=$("$build/admin/vlp-admin" --server "$server" --token "$bootstrap_token" \
  credentials make --role server-admin --name determinism-operator 2>/dev/null)
# $via, when set, is where the robot connects instead (vlp-netcut).
admin() { "$build/admin/vlp-admin" --server "${via:-$server}" --token "$admin_token" --timeout-s 30 "$@"; }
# A robot credential of the recording's building (from its map.json).
robot_credential() {
  local building
  building=$(sed -n 's/.*"building": *"\([^"]*\)".*/\1/p' "$1/map.json" | head -n 1)
  admin credentials make --role robot --building "$building" --name "det-robots-$(basename "$1")" 2>/dev/null
}
# Starts vlp-netcut in front of the server and sets netcut_pid and via.
start_netcut() {
  "$build/tools/netcut/vlp-netcut" --to "${server##*:}" --cut-every-ms 300 --max-cuts 3 >"$work/netcut.log" 2>&1 &
  netcut_pid=$!
  local port
  port=$(first_match 's/^port \([0-9]*\)$/\1/p' "$work/netcut.log") ||
    { echo "determinism.sh: vlp-netcut did not start" >&2; cat "$work/netcut.log" >&2; exit 1; }
  via="127.0.0.1:$port"
}
# Kills the server 5 s from now and starts it again on its port 1 s later.
restart_server_soon() {
  sleep 5
  kill -9 "$server_pid" 2>/dev/null || true
  wait "$server_pid" 2>/dev/null || true
  sleep 1
  start_server "${server##*:}"
}

total=0
differ=0
restart_total=0
restart_differ=0
for rec in "${recordings[@]}"; do
  name=$(basename "$rec")
  out="$work/$name"
  mkdir -p "$out/offline"
  "$build/tools/replay/vlp-replay" "$rec" --out "$out/offline" >"$out/offline.log" 2>&1 ||
    { echo "$name: vlp-replay failed:"; cat "$out/offline.log"; exit 1; }
  admin map upload "$rec/map.json" >/dev/null
  robot_token=$(robot_credential "$rec")
  modes=()
  for i in $(seq 1 "$runs"); do modes+=("fast-$i:--fast"); done
  modes+=("fast-no-hold:--fast --sample-hold-ms 0")
  [ "$rate_1" = 1 ] && modes+=("rate-1:--rate 1")
  modes+=("reconnect:--fast")
  modes+=("rate-4-restart:--rate 4")
  for mode in "${modes[@]}"; do
    label=${mode%%:*}
    restarter=""
    if [ "$label" = rate-4-restart ]; then
      restart_server_soon >"$work/restart.log" 2>&1 &
      restarter=$!
    fi
    [ "$label" = reconnect ] && start_netcut
    replayed=0
    # Every run is the same robot id: a replay neither starts from nor
    # stores what the server learnt about it (Hello.learning EPHEMERAL), as
    # vlp-replay starts from nothing. The restart run is a robot that keeps
    # its learning (--keep-learning, an id of its own per recording): the
    # restarted server starts from what the store kept of it.
    learning=()
    [ "$label" = rate-4-restart ] && learning=(--robot-id "det-$name-restart" --keep-learning)
    # shellcheck disable=SC2086
    admin replay "$rec" --credentials "$robot_token" -o "$out/$label" "${learning[@]}" \
      ${mode#*:} >"$out/$label.log" 2>&1 || replayed=$?
    cut_note=""
    if [ "$label" = reconnect ]; then
      kill "$netcut_pid" 2>/dev/null || true
      wait "$netcut_pid" 2>/dev/null || true
      via=""
      cut_note=" ($(sed -n 's/^cuts \([0-9]*\).*/\1/p' "$work/netcut.log") cuts)"
    fi
    if [ -n "$restarter" ]; then
      wait "$restarter"
      # the restarted server's pid and port, as the subshell found them
      server_pid=$(pgrep -n -f "vlp-server --database $work/maps.db") || true
    fi
    tolerance=()
    if [ "$label" = rate-4-restart ]; then
      tolerance=(--max-position-mm 10 --max-yaw-deg 0.5)
      restart_total=$((restart_total + 1))
    else
      total=$((total + 1))
    fi
    if [ "$replayed" -ne 0 ]; then
      echo "$name $label: vlp-admin replay failed:"; cat "$out/$label.log"
      if [ "$label" = rate-4-restart ]; then restart_differ=$((restart_differ + 1)); else differ=$((differ + 1)); fi
      continue
    fi
    if result=$("$build/tools/compare/vlp-compare" "${tolerance[@]}" "$out/offline/positions.csv" "$out/$label/positions.csv"); then
      echo "$name $label$cut_note: $result"
    else
      echo "$name $label$cut_note: $result"
      if [ "$label" = rate-4-restart ]; then restart_differ=$((restart_differ + 1)); else differ=$((differ + 1)); fi
    fi
  done
done
echo "determinism: $((total - differ)) of $total server runs gave vlp-replay's answers (1 mm, 0.01 deg)"
echo "restarts: $((restart_total - restart_differ)) of $restart_total runs across a server kill -9 answered every frame alike (10 mm, 0.5 deg)"
[ "$differ" -eq 0 ] && [ "$restart_differ" -eq 0 ]
