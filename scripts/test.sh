#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, runs every ctest tier.
# Extra arguments go to ctest (e.g. -L physics, -R Restitution).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --preset release -j "$(nproc)" "$@"
