#!/bin/sh
# `pip install --no-build-isolation` of a COPY of the source tree (another
# folder than the checkout: the CMake build folder must not depend on where
# the tree was first built) into a scratch target (offline, Debian's
# setuptools driving CMake), then: nothing written into the copy, the wheel's
# metadata (license, dependencies, py.typed, bundled scenarios and example
# motor), `import dcservo`, dcservo.data_path, the example notebooks and the
# console command `dcservo` from another folder.
# Usage: pip_check.sh PYTHON SOURCE WORK PIP_BUILD_BASE (PIP_BUILD_BASE is kept:
# the copy's path is the same every run, so the next run only relinks)
set -eu
python=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work/elsewhere" "$work/copy"
# The tree as a user's copy of it: no build folders, no .git.
(cd "$source" && tar --exclude='./build*' --exclude='./.git' --exclude='__pycache__' -cf - .) | tar -C "$work/copy" -xf -
export DCSERVO_PIP_BUILD_DIR="$4"
# Packaging is under test, not speed: the module is compiled without
# optimisation (CMAKE_ARGS follows setup.py's own arguments), about half the
# compile time of a Release build.
export CMAKE_ARGS="-DCMAKE_BUILD_TYPE=None"
"$python" -m pip install --no-build-isolation --no-deps --no-index --no-cache-dir --disable-pip-version-check \
  --quiet --target "$work/target" "$work/copy" > "$work/pip.log" 2>&1 || { tail -40 "$work/pip.log"; exit 1; }
left=$(cd "$work/copy" && ls -d build-pip build *.egg-info python/*.egg-info 2>/dev/null || true)
[ -z "$left" ] || { echo "pip left build folders in the source tree: $left"; exit 1; }
cd "$work/elsewhere"
export PYTHONPATH="$work/target"
"$python" - <<PY
import email, glob, os
import dcservo
assert dcservo.__file__.startswith("$work/target/dcservo/"), dcservo.__file__
assert dcservo.__version__ == open("$source/VERSION").read().strip(), dcservo.__version__
meta = email.message_from_string(open(glob.glob("$work/target/dcservo-*.dist-info/METADATA")[0]).read())
assert meta["License"] == "BSD-3-Clause", meta["License"]
requires = meta.get_all("Requires-Dist")
assert "numpy" in requires and "pandas" in requires, requires
assert any(r.startswith("matplotlib") and "extra" in r for r in requires), requires
assert os.path.exists("$work/target/dcservo/py.typed")
case = dcservo.data_path("scenarios/paper/case-2-2.toml")
motor = dcservo.data_path("examples/lab-motor.toml")
assert str(case).startswith("$work/target/dcservo/_data/"), case
assert str(motor).startswith("$work/target/dcservo/_data/"), motor
r = dcservo.run({"duration_s": 0.2, "controller": [{"type": "lqr"}]})
assert r[0].figures["samples"] == 200, r[0].figures["samples"]
print("pip ok", dcservo.__version__, meta["License"], requires)
PY
# The example notebooks, run top to bottom from the installed package in a folder outside the
# source tree (shortened runs; they find their scenarios with dcservo.data_path).
for nb in "$source"/examples/*.ipynb; do
  cp "$nb" "$work/elsewhere/"
  DCSERVO_NOTEBOOK_DURATION_S=0.5 MPLBACKEND=Agg PYTHONDONTWRITEBYTECODE=1 "$python" -m nbconvert --to notebook \
    --execute --ExecutePreprocessor.timeout=300 --output-dir "$work/elsewhere/executed" \
    "$work/elsewhere/$(basename "$nb")" > "$work/notebook.log" 2>&1 || { tail -40 "$work/notebook.log"; exit 1; }
done
"$work/target/bin/dcservo" keys --no-markdown | grep -q "^duration_s " || { echo "console command dcservo failed"; exit 1; }
"$python" -m dcservo rnu 2> err.txt && exit 1
grep -q "did you mean 'run'" err.txt || { cat err.txt; exit 1; }
