#!/usr/bin/env bash
# cmake --install into a prefix, the prefix moved elsewhere, and the moved tree used from a
# directory outside the sources: the program runs and reports with its own installed scripts,
# and Debian's Python imports the installed package, which finds the installed program.
# usage: relocatable.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/moved"
prefix=$work/moved
cd "$work"
"$prefix/bin/rodpull" --version
test -f "$prefix/share/rodpull/python/rodpull/__init__.py"
test -f "$prefix/share/rodpull/python/report_run.py"
test ! -e "$prefix/share/rodpull/python/tests"
# No text file of the install names the source or the build tree.
src=$(cd "$(dirname "$0")/../.." && pwd)
if grep -rIl -e "$src" -e "$build" "$prefix"; then echo "the install names the source tree"; exit 1; fi
"$prefix/bin/rodpull" run --out run --threads 1 --set container.diameter_m=0.012 --set container.fill_height_m=0.02 \
  --set rod.depth_m=0.008 --set rod.above_m=0.004 --set preparation.relax_block_steps=5000 \
  --set preparation.final_steps=5000 --set withdrawal.travel_m=2e-5 --set output.dump_frames=2 >/dev/null
"$prefix/bin/rodpull" report run --verbose | tee report.txt
grep -q "report: /usr/bin/python3 $prefix/share/rodpull/python/report_run.py" report.txt
test -s run/report/fig3_run.png
PYTHONPATH=$prefix/share/rodpull/python PATH=/usr/bin:/bin /usr/bin/python3 - "$prefix" <<'PY'
import sys
import rodpull
prefix = sys.argv[1]
assert rodpull.__file__.startswith(prefix), rodpull.__file__
assert rodpull.find_binary() == prefix + "/bin/rodpull", rodpull.find_binary()
r = rodpull.load_run("run")
print("installed package:", rodpull.__file__, "| <F> =", r.result["force_mean_N"])
PY
echo "install: ok"
