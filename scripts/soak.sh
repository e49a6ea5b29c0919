#!/usr/bin/env bash
# The soak (issue 13): 2,000 connections on one vlp-server for DURATION_S
# (default 600): 1,900 idle robots that ping, 100 robots streaming at 30 Hz,
# and churn: 50 more robots that connect, stream for 15 s and leave, again
# and again. Every 10 s it samples the server's RSS and open descriptors.
#   scripts/soak.sh [DURATION_S]
# Targets: RSS growth under 5 % from the end of the first minute to the end;
# after every robot left, the server holds as many descriptors as before
# the first came (no leak). A benchmark, not a CI test: it takes the time
# it is given. VLP_BUILD_DIR picks another build (default build/).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
duration=${1:-600}
case "$duration" in ''|*[!0-9]*) echo "soak: DURATION_S must be a number, got '$duration'" >&2; exit 2;; esac
[ "$duration" -ge 120 ] || { echo "soak: DURATION_S must be at least 120 (the first minute is the baseline)" >&2; exit 2; }
build="${VLP_BUILD_DIR:-$root/build}"
for bin in server/vlp-server admin/vlp-admin tools/loadgen/vlp-loadgen; do
  [ -x "$build/$bin" ] || { echo "soak: $build/$bin is missing; run scripts/build.sh first" >&2; exit 1; }
done

work=$(mktemp -d)
server_pid=""
cleanup() {
  jobs -p | xargs -r kill 2>/dev/null || true
  [ -n "$server_pid" ] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
# Over TLS, as robots connect: test certificates for 127.0.0.1.
"$root/scripts/make-test-certificates.sh" "$work/certs" >/dev/null
bootstrap=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')
"$build/server/vlp-server" --database "$work/maps.db" --port 0 --listen 127.0.0.1 --admin-token "$bootstrap" \
  --tls-certificate-file "$work/certs/server.pem" --tls-private-key-file "$work/certs/server.key" --max-connections 2200 --log-level warn >"$work/server.log" 2>&1 &
server_pid=$!
endpoint=""
for _ in $(seq 1 100); do
  endpoint=$(sed -n 's/^listening on \([^ ]*\).*/\1/p' "$work/server.log" | head -n 1)
  [ -n "$endpoint" ] && break
  sleep 0.1
done
[ -n "$endpoint" ] || { echo "soak: vlp-server did not start" >&2; cat "$work/server.log" >&2; exit 1; }
server="127.0.0.1:${endpoint##*:}"
admin() { "$build/admin/vlp-admin" --server "$server" --ca-file "$work/certs/ca.pem" --token "$bootstrap" "$@"; }
operator=$(admin credentials make --role server-admin --name soak-operator)
# The load generator's scene is building 'sim'.
robots=$(admin credentials make --role robot --building sim --name soak-robots)
fds() { find "/proc/$server_pid/fd" -mindepth 1 -maxdepth 1 2>/dev/null | wc -l; }
fd_targets() { find "/proc/$server_pid/fd" -mindepth 1 -maxdepth 1 -printf '%l\n' 2>/dev/null | sed 's/\[[0-9]*\]$//' | sort | uniq -c; }
rss_kib() { sed -n 's/^VmRSS:[[:space:]]*\([0-9]*\) kB/\1/p' "/proc/$server_pid/status"; }

loadgen=("$build/tools/loadgen/vlp-loadgen" --server "$server" --server-pid "$server_pid" --admin-token "$operator"
  --credentials "$robots" --ca-file "$work/certs/ca.pem" --rate-hz 30 --yaw-hz 100)
# A first short run uploads the map and opens what the server keeps open
# (the store's journal files): the baseline is taken after it.
"${loadgen[@]}" --robots 10 --warmup-s 0 --duration-s 3 >"$work/first.log" 2>&1 ||
  { echo "soak: the first run failed:" >&2; tail -5 "$work/first.log" >&2; exit 1; }
sleep 3
fds_before=$(fds)
fd_targets >"$work/fds-before"
rss_before=$(rss_kib)
echo "soak: at $(git -C "$root" rev-parse --short HEAD), $(date -u +%FT%TZ), ${duration} s; server pid $server_pid: $fds_before descriptors, RSS $((rss_before / 1024)) MB with no robot connected"

"${loadgen[@]}" --no-upload --robots 100 --idle-connections 1900 --warmup-s 0 --duration-s "$duration" \
  >"$work/steady.log" 2>&1 &
steady=$!
churn_runs=0
(
  end=$((SECONDS + duration - 25))
  while [ "$SECONDS" -lt "$end" ]; do
    "${loadgen[@]}" --no-upload --robots 50 --warmup-s 0 --duration-s 15 >>"$work/churn.log" 2>&1 || true
    echo run >>"$work/churn.runs"
  done
) &
churner=$!

start=$SECONDS
rss_minute=""
peak_fds=0
while kill -0 "$steady" 2>/dev/null; do
  sleep 10
  kill -0 "$server_pid" 2>/dev/null || { echo "soak: the server died"; tail -20 "$work/server.log"; exit 1; }
  t=$((SECONDS - start))
  rss=$(rss_kib)
  f=$(fds)
  [ "$f" -gt "$peak_fds" ] && peak_fds=$f
  [ -z "$rss_minute" ] && [ "$t" -ge 60 ] && rss_minute=$rss
  echo "$(date -u +%T) t=${t}s RSS $((rss / 1024)) MB, $f descriptors"
  rss_end=$rss
done
wait "$steady" || true
wait "$churner" || true
churn_runs=$(wc -l <"$work/churn.runs" 2>/dev/null || echo 0)
# Closed sessions are gone within the server's close margin.
sleep 5
fds_after=$(fds)
fd_targets >"$work/fds-after"
if [ "$fds_after" -gt "$fds_before" ]; then
  echo "soak: descriptors held after all left that were not before (count target):"
  diff "$work/fds-before" "$work/fds-after" | sed -n 's/^> /  /p'
fi
growth=$(awk -v a="$rss_minute" -v b="$rss_end" 'BEGIN { printf "%.1f", 100 * (b - a) / a }')
grep -E "^(robots|frames sent|frames neither)" "$work/steady.log" | sed 's/^/steady: /'
verdict=met
awk -v g="$growth" 'BEGIN { exit !(g < 5) }' || verdict=missed
[ "$fds_after" -le "$fds_before" ] || verdict=missed
echo "soak: RSS $((rss_minute / 1024)) MB at 1 min -> $((rss_end / 1024)) MB at the end ($growth %); descriptors $fds_before before, $peak_fds at most, $fds_after after all left; $churn_runs churn runs of 50 robots: $verdict"
