#!/usr/bin/env bash
# Formats the C and C++ sources with the repository's .clang-format (clang-format 14, Debian 12).
#   scripts/format.sh          # rewrite the files in place
#   scripts/format.sh --check  # exit 1, listing them, if some file is not formatted (ctest format.check)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files 'src/*.cpp' 'src/*.hpp' 'tests/*.cpp' 'tests/*.hpp' 'tests/*.c' 'bench/*.cpp' 'bench/*.hpp' 2>/dev/null ||
                     find src tests bench \( -name '*.cpp' -o -name '*.hpp' -o -name '*.c' \))
command -v clang-format >/dev/null || { echo "format: clang-format missing (apt-get install clang-format)" >&2; exit 1; }
if [[ ${1:-} == --check ]]; then
  bad=0
  for f in "${files[@]}"; do
    if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then echo "not formatted: $f"; bad=1; fi
  done
  [[ $bad == 0 ]] && echo "format: ${#files[@]} files formatted"
  exit $bad
fi
clang-format -i "${files[@]}"
