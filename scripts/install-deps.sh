#!/usr/bin/env bash
# Installs what gtri needs to build and test on Debian 12 (bookworm); xvfb,
# x11-apps (xwd) and Mesa are for the test that runs the real iv.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PACKAGES=(
  build-essential cmake pkg-config
  libopenimageio-dev openimageio-tools python3-openimageio python3-numpy
  libopenexr-dev libeigen3-dev libcgal-dev libgtest-dev
  xvfb x11-apps libgl1-mesa-dri
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
