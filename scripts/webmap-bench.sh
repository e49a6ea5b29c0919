#!/usr/bin/env bash
# The web map's target: 300 robots at 10 Hz in headless Chromium, every
# robot drawn, page update p99 under 200 ms, no memory growth over 5
# minutes (docs/benchmarks.md "Web map"). Starts vlp-server (TLS with test
# certificates, HTTP on loopback), 300 vlp-loadgen robots at 10 frames/s,
# and tests/web/webmap_bench.mjs on the page. A benchmark, not a CI test:
# run it on a quiet machine.
#   scripts/webmap-bench.sh [ROBOTS] [SECONDS]
# VLP_BUILD_DIR picks another build (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${VLP_BUILD_DIR:-$root/build}
robots=${1:-300}
seconds=${2:-300}
for b in server/vlp-server admin/vlp-admin tools/loadgen/vlp-loadgen web/index.html; do
  [ -e "$build/$b" ] || { echo "webmap-bench: $build/$b is missing; run scripts/build.sh first" >&2; exit 1; }
done
[ -x /usr/bin/chromium ] || { echo "webmap-bench: no /usr/bin/chromium (deploy/install-deps.sh)" >&2; exit 1; }

work=$(mktemp -d)
server_pid=""
loadgen_pid=""
cleanup() {
  # Why the feed closed on the page, if it did (the server's reasons).
  [ -f "$work/server.log" ] && grep 'feed: subscriber' "$work/server.log" | tail -n 5
  for pid in $loadgen_pid $server_pid; do
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      wait "$pid" 2>/dev/null || true
    fi
  done
  rm -rf "$work"
}
trap cleanup EXIT
"$root/scripts/make-test-certificates.sh" "$work/certs" >/dev/null
bootstrap_token=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')
"$build/server/vlp-server" --data-dir "$work" --listen 127.0.0.1 --port 0 --http-port 0 \
  --tls-certificate-file "$work/certs/server.pem" --tls-private-key-file "$work/certs/server.key" \
  --admin-token "$bootstrap_token" --log-target stderr --log-level warn >"$work/server.log" 2>&1 &
server_pid=$!
endpoint=""
for _ in $(seq 1 300); do
  endpoint=$(sed -n 's/^listening on \([^ ,]*\).*/\1/p' "$work/server.log" | head -n 1)
  [ -n "$endpoint" ] && break
  sleep 0.1
done
[ -n "$endpoint" ] || { echo "webmap-bench: vlp-server did not start" >&2; cat "$work/server.log" >&2; exit 1; }
port=${endpoint##*:}
http=$(sed -n 's/^http on \([^ ]*\).*/\1/p' "$work/server.log" | head -n 1)

export VLP_CA_FILE="$work/certs/ca.pem"
admin() { "$build/admin/vlp-admin" --server "127.0.0.1:$port" --token "$bootstrap_token" "$@"; }
building=sim  # vlp-loadgen's scene (sim/scenario.h)
operator_token=$(admin credentials make --role server-admin --name bench-operator)
robot_token=$(admin credentials make --role robot --building "$building" --name bench-robots)
reader_token=$(admin credentials make --role read-only --building "$building" --name bench-reader)

# Robots for the whole run and the page's start-up besides.
"$build/tools/loadgen/vlp-loadgen" --server "127.0.0.1:$port" --ca-file "$work/certs/ca.pem" \
  --admin-token "$operator_token" --credentials "$robot_token" --robots "$robots" --rate-hz 10 --yaw-hz 50 \
  --warmup-s 0 --duration-s $((seconds + 180)) >"$work/loadgen.log" 2>&1 &
loadgen_pid=$!

# The page is opened once vlp-loadgen uploaded its building's map.
for _ in $(seq 1 600); do
  listing=$(curl -sf -H "Authorization: Bearer $reader_token" "http://$http/api/v1/buildings" || true)
  grep -q "\"$building\"" <<<"$listing" && break
  kill -0 "$loadgen_pid" 2>/dev/null || { echo "webmap-bench: vlp-loadgen exited" >&2; cat "$work/loadgen.log" >&2; exit 1; }
  sleep 0.1
done
echo "webmap-bench: $robots robots at 10 Hz, the page in headless Chromium for $seconds s, $(date -u +%FT%TZ)"
# VLP_WEBMAP_BENCH_SCREENSHOT=FILE keeps the page's last view.
shot=()
[ -n "${VLP_WEBMAP_BENCH_SCREENSHOT:-}" ] && shot=(--screenshot "$VLP_WEBMAP_BENCH_SCREENSHOT")
node "$root/tests/web/webmap_bench.mjs" --url "http://$http/map/" --credential "$reader_token" \
  --robots "$robots" --duration-s "$seconds" "${shot[@]}"
