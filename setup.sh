#!/bin/sh
# Installs the Debian packages sdfc needs (only those missing), then configures
# and builds sdfc in ./build. Works as root on a fresh Debian 12; elsewhere it
# uses sudo for the install step. Usage: ./setup.sh [extra cmake args]
set -eu
cd "$(dirname "$0")"

# build tools and libraries; glslang for shader validation (and the standalone
# glslangValidator the tests cross-check with); Mesa's EGL, llvmpipe and OSMesa
# for headless rendering without a GPU; libpng for the images; gnuplot
# (gnuplot-nox) draws sdfc tradeoff's plots; spirv-tools' spirv-val checks the
# Vulkan target's SPIR-V, and Mesa's lavapipe (mesa-vulkan-drivers) with the
# Vulkan loader and headers draws it in the target tests; Chromium (headless,
# software WebGL2) runs the viewer and target tests.
PACKAGES="g++ cmake make libglm-dev libcli11-dev libgtest-dev
  glslang-dev glslang-tools spirv-tools
  libegl-dev libegl1 libegl-mesa0 libgl-dev libgl1-mesa-dri libosmesa6-dev libpng-dev
  gnuplot-nox pkg-config groff-base libonig-dev
  mesa-vulkan-drivers libvulkan-dev libvulkan1
  chromium"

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
