#!/usr/bin/env bash
# ctest deb_package: makes the Debian packages of this build with cpack
# (cmake/VlpPackaging.cmake), unpacks them into a scratch root with
# dpkg -x and checks them:
#   - the four packages, their control fields and Depends;
#   - the files in each, stripped, with no run path into the build tree;
#   - the installed vlp-server: --version, and on port 0 with the shipped
#     example configuration (real tokens put in) it answers /healthz;
#   - the maintainer scripts run on the scratch root (DPKG_ROOT; as root
#     only): the vlp user, /var/lib/vlp, the configuration made once and
#     kept on upgrade, removed on purge;
#   - LimitNOFILE of the unit against the server's own descriptor budget;
#   - systemd-analyze verify of the unit, where it can run.
#
#   package_test.sh BUILD_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
# pipefail: no `cmd | grep -q` below, whose early exit would fail the
# pipeline with SIGPIPE now and then; grep reads captured output instead.

build=$1
source=$2
work=$3

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
skip_check() {
  echo "SKIPPED CHECK: $*"
}

rm -rf "$work"
mkdir -p "$work"
out="$work/out"
root="$work/root"
mkdir -p "$root"

# --- the packages ------------------------------------------------------
# -B keeps them (and CPack's staging) out of the build folder, where
# `cmake --build build --target package` puts a user's.
if ! cpack --config "$build/CPackConfig.cmake" -B "$out" >"$work/cpack.log" 2>&1; then
  cat "$work/cpack.log" >&2
  fail "cpack"
fi

version=$(sed -n 's/^set(CPACK_PACKAGE_VERSION "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
release=$(sed -n 's/^set(CPACK_DEBIAN_PACKAGE_RELEASE "\(.*\)")$/\1/p' "$build/CPackConfig.cmake")
arch=$(dpkg --print-architecture)
[ -n "$version" ] && [ -n "$release" ] || fail "no version in $build/CPackConfig.cmake"
full="$version-$release"

deb() { echo "$out/$1_${full}_${arch}.deb"; }
field() { dpkg-deb -f "$(deb "$1")" "$2"; }

count=$(find "$out" -maxdepth 1 -name '*.deb' | wc -l)
[ "$count" -eq 4 ] || fail "expected 4 packages, cpack made $count: $(ls "$out")"
for p in vlp-server vlp-admin libvlp-sdk0 libvlp-sdk-dev; do
  [ -f "$(deb "$p")" ] || fail "no package $(basename "$(deb "$p")")"
  [ "$(field "$p" Package)" = "$p" ] || fail "$p: Package is '$(field "$p" Package)'"
  [ "$(field "$p" Version)" = "$full" ] || fail "$p: Version is '$(field "$p" Version)', not $full"
  [ "$(field "$p" Architecture)" = "$arch" ] || fail "$p: Architecture is '$(field "$p" Architecture)'"
  [ -n "$(field "$p" Maintainer)" ] || fail "$p: no Maintainer"
  # Every file root-owned, whoever built the package.
  if awk '{ print $2 }' <<<"$(dpkg-deb -c "$(deb "$p")")" | grep -v '^root/root$' >/dev/null; then
    fail "$p: files not owned by root/root"
  fi
  dpkg -x "$(deb "$p")" "$root"
done

# --- Depends -----------------------------------------------------------
server_depends=$(field vlp-server Depends)
# From dpkg-shlibdeps: the libraries vlp-server links.
for lib in libc6 libstdc++6 libspdlog1 libsqlite3-0 libsystemd0 libmosquitto1 libprotobuf; do
  grep -q "$lib" <<<"$server_depends" || fail "vlp-server Depends lacks $lib: $server_depends"
done
grep -qF 'systemd-sysusers | adduser' <<<"$server_depends" || fail "vlp-server Depends lacks the user tools: $server_depends"
grep -qF "vlp-admin (= $full)" <<<"$(field vlp-server Recommends)" || fail "vlp-server does not recommend vlp-admin"
grep -q libc6 <<<"$(field vlp-admin Depends)" || fail "vlp-admin Depends lacks libc6: $(field vlp-admin Depends)"
grep -q libc6 <<<"$(field libvlp-sdk0 Depends)" || fail "libvlp-sdk0 Depends lacks libc6"
grep -qF "libvlp-sdk0 (= $full)" <<<"$(field libvlp-sdk-dev Depends)" ||
  fail "libvlp-sdk-dev must depend on libvlp-sdk0 (= $full): $(field libvlp-sdk-dev Depends)"
[ "$(field libvlp-sdk0 Section)" = libs ] || fail "libvlp-sdk0 Section is '$(field libvlp-sdk0 Section)'"
[ "$(field libvlp-sdk-dev Section)" = libdevel ] || fail "libvlp-sdk-dev Section is '$(field libvlp-sdk-dev Section)'"

# The shlibs file, so that firmware packages depend on the library.
ctrl="$work/control"
mkdir -p "$ctrl/sdk" "$ctrl/server"
dpkg-deb -e "$(deb libvlp-sdk0)" "$ctrl/sdk"
grep -qF "libvlp_sdk 0 libvlp-sdk0 (>= $full)" "$ctrl/sdk/shlibs" || fail "libvlp-sdk0 shlibs: $(cat "$ctrl/sdk/shlibs" 2>&1)"
# The server's maintainer scripts, executable; no conffiles (postinst makes
# the configuration, deploy/debian/postinst says why).
dpkg-deb -e "$(deb vlp-server)" "$ctrl/server"
for s in postinst prerm postrm; do
  [ -x "$ctrl/server/$s" ] || fail "vlp-server has no executable $s"
  cmp -s "$ctrl/server/$s" "$source/deploy/debian/$s" || fail "vlp-server's $s is not deploy/debian/$s"
  sh -n "$ctrl/server/$s" || fail "$s: syntax"
done
[ ! -e "$ctrl/server/conffiles" ] || fail "vlp-server has conffiles: $(cat "$ctrl/server/conffiles")"

# --- files -------------------------------------------------------------
expect_file() {
  [ -e "$root/$1" ] || fail "not installed: /$1"
}
expect_file usr/bin/vlp-server
expect_file usr/bin/vlp-admin
expect_file usr/include/vlp/client.h
expect_file usr/include/vlp/types.h
expect_file usr/lib/systemd/system/vlp-server.service
expect_file usr/lib/sysusers.d/vlp-server.conf
expect_file usr/lib/tmpfiles.d/vlp-server.conf
expect_file usr/share/vlp-server/vlp-server.json
expect_file usr/share/doc/vlp-server/server.md
# The web map and its library with its licence (web/CMakeLists.txt).
expect_file usr/share/vlp-server/web/index.html
expect_file usr/share/vlp-server/web/app.js
expect_file usr/share/vlp-server/web/vendor/uplot/uPlot.esm.js
expect_file usr/share/vlp-server/web/vendor/uplot/LICENSE.txt
config_cmake=$(find "$root/usr/lib" -path '*/cmake/vlp/vlpConfig.cmake' -print -quit)
[ -n "$config_cmake" ] || fail "not installed: /usr/lib/.../cmake/vlp/vlpConfig.cmake"
library=$(find "$root/usr/lib" -name 'libvlp_sdk.so.0' -print -quit)
[ -n "$library" ] || fail "not installed: libvlp_sdk.so.0"
[ ! -e "$root/usr/bin/vlp-demo-fleet" ] || fail "the demo robots are packaged"
# Each file in its own package: the library in libvlp-sdk0, its link and
# the headers in libvlp-sdk-dev.
runtime_files=$(dpkg-deb -c "$(deb libvlp-sdk0)")
dev_files=$(dpkg-deb -c "$(deb libvlp-sdk-dev)")
grep -q 'libvlp_sdk\.so\.0\.' <<<"$runtime_files" || fail "libvlp-sdk0 lacks the library"
if grep -q 'include/\|libvlp_sdk\.so ->' <<<"$runtime_files"; then fail "libvlp-sdk0 has development files"; fi
grep -q 'libvlp_sdk\.so ->' <<<"$dev_files" || fail "libvlp-sdk-dev lacks the libvlp_sdk.so link"

for elf in "$root/usr/bin/vlp-server" "$root/usr/bin/vlp-admin" "$library"; do
  grep -q 'not stripped' <<<"$(file -L "$elf")" && fail "$elf is not stripped"
  if grep -E 'RPATH|RUNPATH' <<<"$(readelf -d "$elf")" | grep -F "$build" >/dev/null; then
    fail "$elf has a run path into the build tree: $(readelf -d "$elf" | grep -E 'RPATH|RUNPATH')"
  fi
  if grep -q 'not found' <<<"$(ldd "$elf")"; then fail "$elf: $(ldd "$elf" | grep 'not found')"; fi
done

# --- the installed server ----------------------------------------------
grep -qF "vlp-server $version" <<<"$("$root/usr/bin/vlp-server" --version)" ||
  fail "vlp-server --version: $("$root/usr/bin/vlp-server" --version 2>&1)"
"$root/usr/bin/vlp-admin" --help >/dev/null || fail "vlp-admin --help"

# The shipped example with its placeholders replaced, as an operator does.
token() { head -c 32 /dev/urandom | base64 | tr -d '/+=\n'; }
# Its TLS certificate and key where the example names them (/etc/vlp/tls/),
# here a scratch folder with test certificates.
"$source/scripts/make-test-certificates.sh" "$work/tls" >/dev/null
grep -qF '"/etc/vlp/tls/server.pem"' "$root/usr/share/vlp-server/vlp-server.json" ||
  fail "the example config does not name /etc/vlp/tls/server.pem"
sed -E -e "s/\"change-me-[a-z]*\"/\"$(token)\"/g" -e "s#/etc/vlp/tls/#$work/tls/#g" \
  "$root/usr/share/vlp-server/vlp-server.json" >"$work/vlp-server.json"
if grep -q change-me "$work/vlp-server.json"; then fail "placeholders left in the test config"; fi
mkdir -p "$work/data"
# The example's max_connections (2000) needs more descriptors than a test
# machine may allow; the budget check itself is the server's own tests'.
"$root/usr/bin/vlp-server" --config "$work/vlp-server.json" --listen 127.0.0.1 --port 0 --http-port 0 \
  --data-dir "$work/data" --max-connections 100 --log-target stderr >"$work/server.out" 2>"$work/server.err" &
server_pid=$!
stop_server() {
  if [ -n "${server_pid:-}" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"
    wait "$server_pid" || true
  fi
}
trap stop_server EXIT
http_port=""
for _ in $(seq 1 300); do
  http_port=$(sed -n 's/^http on 127\.0\.0\.1:\([0-9]*\)$/\1/p' "$work/server.out")
  [ -n "$http_port" ] && break
  kill -0 "$server_pid" 2>/dev/null || fail "the installed vlp-server exited: $(cat "$work/server.err")"
  sleep 0.1
done
[ -n "$http_port" ] || fail "the installed vlp-server did not listen within 30 s: $(cat "$work/server.err")"
health=$(curl -sS -o "$work/healthz" -w '%{http_code}' "http://127.0.0.1:$http_port/healthz") || fail "curl /healthz"
[ "$health" = 200 ] || fail "/healthz answered $health: $(cat "$work/healthz")"
# The web map from /usr/share/vlp-server/web, found beside /usr/bin.
page=$(curl -sS -o "$work/map.html" -w '%{http_code}' "http://127.0.0.1:$http_port/map/") || fail "curl /map/"
[ "$page" = 200 ] || fail "/map/ answered $page: $(cat "$work/map.html")"
grep -q '<title>vlp live map</title>' "$work/map.html" || fail "/map/ is not the web map: $(head -c 300 "$work/map.html")"
kill -TERM "$server_pid"
server_status=0
wait "$server_pid" || server_status=$?
server_pid=""
[ "$server_status" -eq 0 ] || fail "the installed vlp-server exited $server_status after SIGTERM: $(cat "$work/server.err")"
[ -f "$work/data/maps.db" ] || fail "the installed vlp-server made no maps.db in --data-dir"

# --- the unit ----------------------------------------------------------
unit="$root/usr/lib/systemd/system/vlp-server.service"
for line in 'Type=notify' 'NotifyAccess=main' 'User=vlp' 'StateDirectory=vlp' 'NoNewPrivileges=yes' \
  'ProtectSystem=strict' 'ProtectHome=yes' 'PrivateTmp=yes' 'RestrictAddressFamilies=AF_INET AF_INET6 AF_UNIX' \
  'ExecStart=/usr/bin/vlp-server --config /etc/vlp/vlp-server.json --data-dir /var/lib/vlp'; do
  grep -qxF "$line" "$unit" || fail "the unit lacks '$line'"
done
grep -qE '^WatchdogSec=[1-9]' "$unit" || fail "the unit has no WatchdogSec"
# Any max_connections the config accepts must fit the unit's descriptor
# limit, or a valid config would not start under systemd.
max_connections=$(sed -n 's/.*kMaxConfigurableConnections = \([0-9]*\);.*/\1/p' "$source/server/server_config.h")
reserved=$(sed -n 's/.*kReservedDescriptors = \([0-9]*\);.*/\1/p' "$source/server/descriptor_budget.h")
nofile=$(sed -n 's/^LimitNOFILE=\([0-9]*\)$/\1/p' "$unit")
[ -n "$max_connections" ] && [ -n "$reserved" ] && [ -n "$nofile" ] || fail "cannot read the descriptor figures"
[ "$nofile" -ge $((max_connections + reserved)) ] ||
  fail "LimitNOFILE=$nofile is below kMaxConfigurableConnections + kReservedDescriptors = $((max_connections + reserved))"

host_units=/usr/lib/systemd/system
[ -e "$host_units/sysinit.target" ] || host_units=/lib/systemd/system
if ! command -v systemd-analyze >/dev/null 2>&1; then
  skip_check "systemd-analyze is not installed"
elif [ ! -e "$host_units/sysinit.target" ]; then
  skip_check "systemd-analyze verify: no systemd units on this machine to resolve the unit's dependencies"
else
  # A root of its own: the unit, its ExecStart binary, and this machine's
  # units for what it depends on (sysinit.target, network-online.target).
  # A container without a running systemd verifies that way too.
  verify_root="$work/verify-root"
  mkdir -p "$verify_root/usr/lib/systemd" "$verify_root/usr/bin"
  cp -a "$host_units" "$verify_root/usr/lib/systemd/system"
  cp "$unit" "$verify_root/usr/lib/systemd/system/vlp-server.service"
  cp "$root/usr/bin/vlp-server" "$verify_root/usr/bin/vlp-server"
  verify_status=0
  systemd-analyze verify --root="$verify_root" /usr/lib/systemd/system/vlp-server.service \
    >"$work/verify.log" 2>&1 || verify_status=$?
  # Unknown keys are only warnings ("..., ignoring") with status 0.
  if [ "$verify_status" -eq 0 ] && ! grep -qiE 'unknown|ignoring|invalid|failed' "$work/verify.log"; then
    echo "systemd-analyze verify: ok"
  elif grep -q 'vlp-server' "$work/verify.log"; then
    cat "$work/verify.log" >&2
    fail "systemd-analyze verify found problems in the unit"
  else
    skip_check "systemd-analyze verify cannot run here: $(head -3 "$work/verify.log" | tr '\n' ' ')"
  fi
fi

# --- the maintainer scripts on the scratch root --------------------------
if [ "$(id -u)" -ne 0 ]; then
  skip_check "maintainer scripts: they chown files, which needs root"
elif ! command -v systemd-sysusers >/dev/null 2>&1 || ! command -v systemd-tmpfiles >/dev/null 2>&1; then
  skip_check "maintainer scripts: systemd-sysusers and systemd-tmpfiles are needed for a scratch root"
else
  mkdir -p "$root/etc"
  touch "$root/etc/passwd" "$root/etc/group" "$root/etc/shadow" "$root/etc/gshadow"
  export DPKG_ROOT="$root"
  "$ctrl/server/postinst" configure "" >"$work/postinst.log" 2>&1 || fail "postinst configure: $(cat "$work/postinst.log")"
  passwd_line=$(grep '^vlp:' "$root/etc/passwd") || fail "postinst made no vlp user"
  grep -qE ':/var/lib/vlp:/(usr/)?s?bin/nologin$' <<<"$passwd_line" || fail "vlp user: $passwd_line"
  gid=$(awk -F: '$1 == "vlp" { print $3 }' "$root/etc/group")
  uid=$(echo "$passwd_line" | cut -d: -f3)
  [ -n "$gid" ] || fail "postinst made no vlp group"
  [ "$uid" -lt 1000 ] || fail "vlp is not a system user (uid $uid)"
  [ "$(stat -c '%a %u %g' "$root/etc/vlp/vlp-server.json")" = "640 0 $gid" ] ||
    fail "/etc/vlp/vlp-server.json is $(stat -c '%a %u %g' "$root/etc/vlp/vlp-server.json"), not 640 root:vlp"
  cmp -s "$root/etc/vlp/vlp-server.json" "$root/usr/share/vlp-server/vlp-server.json" || fail "the configuration is not the example"
  [ "$(stat -c '%a %u %g' "$root/var/lib/vlp")" = "750 $uid $gid" ] ||
    fail "/var/lib/vlp is $(stat -c '%a %u %g' "$root/var/lib/vlp"), not 750 vlp:vlp"
  grep -q 'systemctl enable --now vlp-server' "$work/postinst.log" || fail "postinst does not tell how to start: $(cat "$work/postinst.log")"
  # An upgrade keeps the operator's configuration and the user.
  echo '{"admin_token": "the operator set this"}' >"$root/etc/vlp/vlp-server.json"
  "$ctrl/server/postinst" configure "$full" >"$work/postinst2.log" 2>&1 || fail "postinst on upgrade: $(cat "$work/postinst2.log")"
  grep -q 'the operator set this' "$root/etc/vlp/vlp-server.json" || fail "an upgrade replaced the configuration"
  [ "$(grep -c '^vlp:' "$root/etc/passwd")" -eq 1 ] || fail "an upgrade made a second vlp user"
  "$ctrl/server/prerm" remove || fail "prerm remove"
  "$ctrl/server/postrm" remove || fail "postrm remove"
  [ -e "$root/etc/vlp/vlp-server.json" ] || fail "remove (not purge) dropped the configuration"
  mkdir -p "$root/etc/systemd/system/multi-user.target.wants"
  ln -s /usr/lib/systemd/system/vlp-server.service "$root/etc/systemd/system/multi-user.target.wants/vlp-server.service"
  "$ctrl/server/postrm" purge >"$work/purge.log" || fail "postrm purge"
  [ ! -e "$root/etc/vlp" ] || fail "purge left /etc/vlp"
  [ ! -L "$root/etc/systemd/system/multi-user.target.wants/vlp-server.service" ] || fail "purge left the enablement link"
  [ -d "$root/var/lib/vlp" ] || fail "purge removed the map database's folder"
  "$ctrl/server/postinst" bogus >/dev/null 2>&1 && fail "postinst accepted an unknown argument"
  unset DPKG_ROOT
fi

echo "deb_package: 4 packages of $full checked"
