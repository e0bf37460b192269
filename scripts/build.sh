#!/usr/bin/env bash
# Installs what is missing, then configures and builds the release preset into build/.
# The release preset makes every compiler warning an error (RODPULL_WERROR; -DRODPULL_WERROR=OFF
# for a compiler other than Debian 12's GCC 12).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
