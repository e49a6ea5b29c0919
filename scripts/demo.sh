#!/usr/bin/env bash
# The README's demo command. Installs what is missing and builds, then:
#   1. renders (once, cached) the simulated robots' camera stream,
#   2. makes a test CA and a server certificate for localhost with openssl
#      (scripts/make-test-certificates.sh, into data/demo/certs/) and starts
#      vlp-server over TLS 1.3 on a SQLite map database in data/demo/,
#   3. makes an operator's and the robots' credentials with the bootstrap
#      token and uploads the sample building map with vlp-admin,
#   4. streams several simulated robots through the SDK (over TLS, checking
#      the server's certificate against that CA), showing their
#      positions live with the error against ground truth, then a summary;
#      meanwhile the live web map shows them in a browser (its address and
#      the read-only credential to paste are printed before step 4).
# Options (environment): VLP_DEMO_ROBOTS (default 4), VLP_DEMO_SECONDS (120:
# time to open the map and watch).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$root/build"
robots=${VLP_DEMO_ROBOTS:-4}
seconds=${VLP_DEMO_SECONDS:-120}

"$root/scripts/build.sh" "$build"

server_bin="$build/server/vlp-server"
admin_bin="$build/admin/vlp-admin"
fleet_bin="$build/tools/demo_fleet/vlp-demo-fleet"
for b in "$server_bin" "$admin_bin" "$fleet_bin"; do
  [ -x "$b" ] || { echo "demo: $b was not built" >&2; exit 1; }
done

data="$root/data/demo"
mkdir -p "$data"
# The bootstrap admin token, made for this run: it only makes credentials
# (docs/admin-cli.md, "credentials"); step 3 makes an operator's and the
# robots' with it.
bootstrap_token=$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')

echo "== 1/4 simulated camera stream (rendered once, then cached in $data/fleet)"
map_file=$("$fleet_bin" --prepare-only --data-dir "$data/fleet" | tail -n 1)
[ -f "$map_file" ] || { echo "demo: no map file at '$map_file'" >&2; exit 1; }

echo "== 2/4 vlp-server over TLS on $data/maps.db"
# Test certificates (the CA's key lies beside them): for this machine's
# demo only; a deployment uses its own CA (docs/server.md, "TLS").
certs="$data/certs"
"$root/scripts/make-test-certificates.sh" "$certs"
server_log="$data/server.log"
"$server_bin" --data-dir "$data" --port 0 --http-port 0 \
  --tls-certificate-file "$certs/server.pem" --tls-private-key-file "$certs/server.key" \
  --admin-token "$bootstrap_token" >"$server_log" 2>&1 &
server_pid=$!
cleanup() {
  if kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
}
trap cleanup EXIT INT TERM

endpoint=""
for _ in $(seq 1 100); do
  endpoint=$(sed -n 's/^listening on \([^ ]*\).*/\1/p' "$server_log" | head -n 1)
  [ -n "$endpoint" ] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$server_log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$endpoint" ] || { echo "demo: server did not start" >&2; cat "$server_log" >&2; exit 1; }
port=${endpoint##*:}
echo "   listening on 127.0.0.1:$port, TLS 1.3, certificate for localhost / 127.0.0.1 from $certs/ca.pem (log: $server_log)"
http=$(sed -n 's/^http on \([^ ]*\).*/\1/p' "$server_log" | head -n 1)
[ -n "$http" ] && echo "   metrics at http://$http/metrics, readiness at http://$http/readyz"

# vlp-admin and the robots verify the server against the demo CA.
export VLP_CA_FILE="$certs/ca.pem"
bootstrap() { "$admin_bin" --server "127.0.0.1:$port" --token "$bootstrap_token" "$@"; }
building=$(sed -n 's/.*"building": *"\([^"]*\)".*/\1/p' "$map_file" | head -n 1)
run_id=$(date +%Y%m%dT%H%M%S)  # names are unique in the store, which data/demo keeps

echo "== 3/4 credentials, and the sample building map ($map_file)"
admin_token=$(bootstrap credentials make --role server-admin --name "demo-operator-$run_id")
robot_token=$(bootstrap credentials make --role robot --building "$building" --name "demo-robots-$run_id")
reader_token=$(bootstrap credentials make --role read-only --building "$building" --name "demo-reader-$run_id")
admin() { "$admin_bin" --server "127.0.0.1:$port" --token "$admin_token" "$@"; }
admin map upload "$map_file"
admin map list
if [ -n "$http" ]; then
  echo "   the robots' positions (a read-only credential of $building):"
  echo "   curl -H 'Authorization: Bearer $reader_token' http://$http/api/v1/buildings/$building/robots"
  echo
  echo "   LIVE MAP: open http://$http/map/ in a browser and paste the read-only credential"
  echo "     $reader_token"
  echo "   (it stays in that tab; set VLP_DEMO_SECONDS for a longer run)"
  echo
fi

echo "== 4/4 $robots simulated robots streaming through the SDK for ${seconds} s"
"$fleet_bin" --server "127.0.0.1:$port" --robots "$robots" --duration-s "$seconds" \
  --data-dir "$data/fleet" --credentials "$robot_token" --ca-file "$certs/ca.pem"

echo "== server statistics"
admin stats
