#!/usr/bin/env bash
# The README's main command: install, build, then run the main job into runs/.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
out="runs/demo-$(date +%Y%m%d-%H%M%S)"
build/rodpull demo --out "$out"
