#!/bin/sh
# Installs the Debian 12 packages that building, baking, rendering and the
# tests need. Idempotent: quiet and quick when everything is present.
set -eu
PACKAGES="build-essential pkg-config meson ninja-build
  libembree-dev libtinygltf-dev nlohmann-json3-dev libstb-dev libopenimageio-dev openimageio-tools
  glslang-tools libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  libglfw3-dev libimgui-dev libx11-dev xvfb xauth clang libclang-rt-14-dev gnuplot-nox python3
  libeigen3-dev"
missing=""
for p in $PACKAGES; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
echo "setup: installing:$missing" >&2
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >/dev/null
# shellcheck disable=SC2086
$SUDO apt-get install -y -q $missing >/dev/null
