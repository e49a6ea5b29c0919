#!/usr/bin/env bash
# ctest webmap_browser: the web map in headless Chromium with the demo's
# robots. Starts vlp-server (TLS for the robots, with the build's test
# certificates; HTTP on loopback), makes a robot and a read-only credential
# with the bootstrap token, uploads the demo building's map, streams the
# demo robots (vlp-demo-fleet), and runs webmap_browser_test.mjs on the
# page; the screenshot stays in WORK_DIR/webmap.png (a test artefact).
#
#   webmap_browser_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail

build=$1
source=$2
work=$3
robots=${VLP_WEBMAP_TEST_ROBOTS:-6}

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
command -v node >/dev/null || fail "no node: install nodejs (deploy/install-deps.sh)"
[ -x /usr/bin/chromium ] || [ -n "${VLP_CHROMIUM:-}" ] ||
  fail "no /usr/bin/chromium: install Debian's chromium (deploy/install-deps.sh)"

server_bin="$build/server/vlp-server"
admin_bin="$build/admin/vlp-admin"
fleet_bin="$build/tools/demo_fleet/vlp-demo-fleet"
certs="$build/test-certificates"
[ -f "$build/web/index.html" ] || fail "no $build/web/index.html: the web map was not built"

mkdir -p "$work"
data="$work/data"
rm -rf "$data"
mkdir -p "$data"
# The rendered camera stream is kept between runs (it takes a while).
map_file=$("$fleet_bin" --prepare-only --data-dir "$work/fleet" | tail -n 1)
[ -f "$map_file" ] || fail "vlp-demo-fleet made no map file ('$map_file')"

bootstrap_token=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')
"$server_bin" --data-dir "$data" --listen 127.0.0.1 --port 0 --http-port 0 \
  --tls-certificate-file "$certs/server.pem" --tls-private-key-file "$certs/server.key" \
  --admin-token "$bootstrap_token" --log-target stderr >"$work/server.log" 2>&1 &
server_pid=$!
fleet_pid=""
cleanup() {
  for pid in $fleet_pid $server_pid; do
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null || true
      wait "$pid" 2>/dev/null || true
    fi
  done
}
trap cleanup EXIT

endpoint=""
for _ in $(seq 1 300); do
  endpoint=$(sed -n 's/^listening on \([^ ,]*\).*/\1/p' "$work/server.log" | head -n 1)
  [ -n "$endpoint" ] && break
  kill -0 "$server_pid" 2>/dev/null || fail "vlp-server exited: $(cat "$work/server.log")"
  sleep 0.1
done
[ -n "$endpoint" ] || fail "vlp-server did not listen within 30 s: $(cat "$work/server.log")"
port=${endpoint##*:}
http=$(sed -n 's/^http on \([^ ]*\).*/\1/p' "$work/server.log" | head -n 1)
[ -n "$http" ] || fail "vlp-server has no HTTP side: $(cat "$work/server.log")"

export VLP_CA_FILE="$certs/ca.pem"
admin() { "$admin_bin" --server "127.0.0.1:$port" --token "$1" "${@:2}"; }
building=$(sed -n 's/.*"building": *"\([^"]*\)".*/\1/p' "$map_file" | head -n 1)
operator_token=$(admin "$bootstrap_token" credentials make --role server-admin --name webmap-operator)
robot_token=$(admin "$bootstrap_token" credentials make --role robot --building "$building" --name webmap-robots)
reader_token=$(admin "$bootstrap_token" credentials make --role read-only --building "$building" --name webmap-reader)
admin "$operator_token" map upload "$map_file" >"$work/upload.log" || fail "map upload: $(cat "$work/upload.log")"

"$fleet_bin" --server "127.0.0.1:$port" --robots "$robots" --duration-s 600 --data-dir "$work/fleet" \
  --credentials "$robot_token" --ca-file "$certs/ca.pem" >"$work/fleet.log" 2>&1 &
fleet_pid=$!

rm -f "$work/webmap.png"
node "$source/tests/web/webmap_browser_test.mjs" --url "http://$http/map/" --credential "$reader_token" \
  --robots "$robots" --screenshot "$work/webmap.png" ||
  fail "the browser test failed (server log $work/server.log, robots $work/fleet.log)"
[ -s "$work/webmap.png" ] || fail "no screenshot at $work/webmap.png"
