#!/usr/bin/env bash
# Installs the Debian 12 packages rodpull needs to build, test and plot; does nothing when they
# are all present. Run as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  g++ cmake ninja-build git
  libtomlplusplus-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libhdf5-dev libgsl-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib python3-numpy python3-h5py python3-pandas python3-pytest python3-meshio
  lammps
  time clang-format
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

register_python_package() {
  # `import rodpull` in Debian's interpreter (docs/python.md): a .pth file in its site-packages
  # (as root) or the user's site (otherwise) that points at this clone's python/.
  local src site
  src="$(cd "$(dirname "$0")/.." && pwd)/python"
  if [[ $(id -u) -eq 0 ]]; then
    site=$(/usr/bin/python3 -c 'import site; print(site.getsitepackages()[0])')
  else
    site=$(/usr/bin/python3 -m site --user-site)
  fi
  if [[ $(cat "$site/rodpull.pth" 2>/dev/null) != "$src" ]]; then
    mkdir -p "$site"
    echo "$src" >"$site/rodpull.pth"
    echo "install-deps: the Python package rodpull ($src) registered in $site" >&2
  fi
}

if ((${#missing[@]} == 0)); then
  register_python_package
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
register_python_package
