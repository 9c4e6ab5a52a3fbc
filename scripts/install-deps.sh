#!/usr/bin/env bash
# Installs the Debian 12 packages opticap builds against, if any is missing.
# Idempotent: checks first and runs `apt-get update` at most once.
set -euo pipefail

packages=(
  cmake make ninja-build pkg-config g++ clang libclang-rt-14-dev lld
  libgtest-dev libgmock-dev libbenchmark-dev
  libeigen3-dev libceres-dev libopencv-dev libapriltag-dev libglm-dev
  libaravis-dev libusb-1.0-0-dev libpng-dev libjpeg-dev
  nlohmann-json3-dev libtomlplusplus-dev
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$package")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages ${missing[*]}; run as root (or install them with apt-get)" >&2
  exit 1
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
