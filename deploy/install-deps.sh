#!/usr/bin/env bash
# Installs every Debian 12 package vlp needs to build, test and run.
# Idempotent: packages already present are skipped, so a second run is quick.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libboost1.81-dev
  libprotobuf-dev protobuf-compiler
  libopencv-dev libdeflate-dev libzstd-dev libpng-dev
  libeigen3-dev
  libsqlite3-dev sqlite3
  libssl-dev openssl
  libcli11-dev libspdlog-dev nlohmann-json3-dev
  libsystemd-dev  # sd_notify and the journal (server/systemd_notifier.h)
  libmosquitto-dev mosquitto mosquitto-clients  # MQTT (server/mqtt_publisher.h) and its system test
  file curl  # cpack's DEB generator; tests/packaging
  libgtest-dev libgmock-dev libbenchmark-dev
  prometheus
  clang libclang-rt-14-dev
  chromium  # the web map's browser test (tests/web: driven over the DevTools protocol, no driver)
)
# The web map's libraries come from the npm registry at build time
# (web/CMakeLists.txt). A Node.js that brings its own npm (NodeSource's
# nodejs) is kept: Debian's npm package would conflict with it.
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
