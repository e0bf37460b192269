#!/usr/bin/env bash
# The README's main command: install, build, then run the main job (the embedded default
# scenario: bed preparation, withdrawal, measurements) into runs/default-<time>.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
out="runs/default-$(date +%Y%m%d-%H%M%S)"
build/rodpull run --out "$out"
echo "main: run directory $out"
