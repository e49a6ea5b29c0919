#!/usr/bin/env bash
# The 300-robot target with MQTT on (docs/benchmarks.md "MQTT"): a real
# mosquitto on a free loopback port, vlp-loadgen spawning the server with an
# mqtt section (10 Hz per robot, QoS 0), and mosquitto_sub as the
# integrator, stamping each message as it arrives. Prints the load
# generator's verdict lines and MQTT's messages per second and delay
# (answered_unix_ns, the server's clock at the answer, to mosquitto_sub's
# receive time, one machine's clock).
#   scripts/loadgen-mqtt.sh [extra vlp-loadgen flags...]     (e.g. --feed-subscribers 5)
# VLP_ROBOTS (300) and VLP_DURATION_S (20) set the load; VLP_MQTT=off runs
# the same without MQTT (the A/B).
# Needs a build (scripts/build.sh) and mosquitto, mosquitto-clients
# (deploy/install-deps.sh); runs on this machine, nothing else should.
# VLP_BUILD_DIR picks another build (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${VLP_BUILD_DIR:-$root/build}"
loadgen="$build/tools/loadgen/vlp-loadgen"
[ -x "$loadgen" ] || { echo "loadgen-mqtt: $loadgen is missing; run scripts/build.sh first" >&2; exit 1; }
broker=$(PATH="$PATH:/usr/sbin:/usr/local/sbin" command -v mosquitto) ||
  { echo "loadgen-mqtt: mosquitto is not installed (deploy/install-deps.sh)" >&2; exit 1; }
command -v mosquitto_sub >/dev/null || { echo "loadgen-mqtt: mosquitto_sub is not installed (mosquitto-clients)" >&2; exit 1; }

work=$(mktemp -d)
broker_pid=""
sub_pid=""
cleanup() {
  [ -n "$sub_pid" ] && kill "$sub_pid" 2>/dev/null || true
  [ -n "$broker_pid" ] && kill "$broker_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# A free loopback port: bound to 0 and let go.
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
{
  echo "listener $port 127.0.0.1"
  echo "allow_anonymous true"
  echo "persistence false"
  echo "log_dest stdout"
  [ "$(id -u)" = 0 ] && echo "user root"
} >"$work/mosquitto.conf"
"$broker" -c "$work/mosquitto.conf" >"$work/mosquitto.log" 2>&1 &
broker_pid=$!
for _ in $(seq 50); do (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break; sleep 0.1; done

enabled=true
[ "${VLP_MQTT:-on}" = off ] && enabled=false
printf '{"mqtt": {"enabled": %s, "host": "127.0.0.1", "port": %s, "rate_hz": 10, "qos": 0}}\n' \
  "$enabled" "$port" >"$work/vlp-server.json"
mosquitto_sub -h 127.0.0.1 -p "$port" -t 'vlp/#' -F '%U %p' >"$work/received" &
sub_pid=$!

echo "loadgen-mqtt: MQTT $enabled, broker 127.0.0.1:$port, at $(git -C "$root" rev-parse --short HEAD), $(date -u +%FT%TZ)"
rc=0
"$loadgen" --spawn-server --plain --robots "${VLP_ROBOTS:-300}" --rate-hz 30 --yaw-hz 100 \
  --duration-s "${VLP_DURATION_S:-20}" \
  --server-arg="--config=$work/vlp-server.json" "$@" >"$work/loadgen.log" 2>&1 || rc=$?
grep -E '^(robots:|frames sent|answers per second|latency frame->answer|answers over|server pid|loadgen:)' \
  "$work/loadgen.log" || tail -5 "$work/loadgen.log"
kill "$sub_pid" 2>/dev/null || true
wait "$sub_pid" 2>/dev/null || true
sub_pid=""

# Messages over the subscriber's first to last, and each one's delay.
awk '{
  if (match($0, /"answered_unix_ns":[0-9]+/)) {
    answered_ms = substr($0, RSTART + 19, RLENGTH - 19) / 1e6
    received_ms = $1 * 1e3
    print received_ms - answered_ms
    if (n == 0) first = $1
    last = $1; n++
  }
} END {
  if (n > 1) printf "mqtt: %d messages over %.1f s, %.0f per second\n", n, last - first, n / (last - first) > "/dev/stderr"
  else print "mqtt: no message received" > "/dev/stderr"
}' "$work/received" | sort -n >"$work/delays_ms"
count=$(wc -l <"$work/delays_ms")
if [ "$count" -gt 0 ]; then
  p50=$(sed -n "$(( (count + 1) / 2 ))p" "$work/delays_ms")
  p99=$(sed -n "$(( (count * 99 + 99) / 100 ))p" "$work/delays_ms")
  max=$(tail -1 "$work/delays_ms")
  printf 'mqtt: answered -> received p50 %.1f ms, p99 %.1f ms, max %.1f ms\n' "$p50" "$p99" "$max"
fi
exit "$rc"
