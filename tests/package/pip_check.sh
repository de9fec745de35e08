#!/bin/sh
# `pip install --no-build-isolation` of the source tree into a scratch target
# (offline, Debian's setuptools driving CMake), then `import dcservo` and the
# console command `dcservo` from another folder.
# Usage: pip_check.sh PYTHON SOURCE WORK CMAKE_BUILD (CMAKE_BUILD is kept: the next
# run only relinks; at the depth of the main build folder it shares its ccache entries)
set -eu
python=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work/elsewhere"
export DCSERVO_PIP_BUILD_DIR="$4"
"$python" -m pip install --no-build-isolation --no-deps --no-index --no-cache-dir --disable-pip-version-check \
  --quiet --target "$work/target" "$source" > "$work/pip.log" 2>&1 || { tail -40 "$work/pip.log"; exit 1; }
cd "$work/elsewhere"
export PYTHONPATH="$work/target"
"$python" - <<PY
import dcservo
assert dcservo.__file__.startswith("$work/target/dcservo/"), dcservo.__file__
assert dcservo.__version__ == open("$source/VERSION").read().strip(), dcservo.__version__
r = dcservo.run({"duration_s": 0.2, "controller": [{"type": "lqr"}]})
assert r[0].figures["samples"] == 200, r[0].figures["samples"]
print("pip ok", dcservo.__version__)
PY
"$work/target/bin/dcservo" keys --no-markdown | grep -q "^duration_s " || { echo "console command dcservo failed"; exit 1; }
"$python" -m dcservo rnu 2> err.txt && exit 1
grep -q "did you mean 'run'" err.txt || { cat err.txt; exit 1; }
