#!/usr/bin/env bash
# Installs the Debian 12 packages rodpull needs to build, test and plot; does nothing when they
# are all present. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  g++ cmake ninja-build git
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libhdf5-dev libgsl-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib python3-numpy python3-h5py
  lammps
  time
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
