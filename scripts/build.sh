#!/usr/bin/env bash
# Installs what is missing, then configures and builds the release preset into build/.
# RODPULL_WERROR=ON (as scripts/test.sh sets it) makes every compiler warning an error.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release -DRODPULL_WERROR="${RODPULL_WERROR:-OFF}" >/dev/null
cmake --build --preset release
