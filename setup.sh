#!/bin/sh
# Installs the Debian packages sdfc needs (only those missing), then configures
# and builds sdfc in ./build. Works as root on a fresh Debian 12; elsewhere it
# uses sudo for the install step. Usage: ./setup.sh [extra cmake args]
set -eu
cd "$(dirname "$0")"

PACKAGES="g++ cmake make libglm-dev libcli11-dev libgtest-dev"

missing=""
for p in $PACKAGES; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j "$(nproc)"
