#!/bin/sh
# The .deb from `cpack -G DEB`, unpacked into a scratch root (dpkg-deb -x),
# runs: `dcservo run` writes summary.json, `dcservo paper` hands its plotting
# code from inside the unpacked tree to Python (not from the source tree),
# and the Python package imports from there. Usage: deb_check.sh BUILD SOURCE WORK
set -eu
build=$1 source=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
(cd "$build" && cpack -G DEB -B "$work/cpack" > "$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; exit 1; }
deb=$(ls "$work"/cpack/dcservo_*.deb)
dpkg-deb --info "$deb" | grep -q "Package: dcservo" || { echo "not a dcservo package"; exit 1; }
dpkg-deb --info "$deb" | grep -q "Depends:.*libstdc++6" || { echo "no Depends on libstdc++6"; exit 1; }
root=$work/root
dpkg-deb -x "$deb" "$root"
exe=$(find "$root" -path '*/bin/dcservo' -type f)
[ -x "$exe" ] || { echo "no bin/dcservo in the package"; exit 1; }
prefix=$(dirname "$(dirname "$exe")")
unset DCSERVO_PYTHON_PATH
cd "$work"   # not the source tree, not the build tree
"$exe" run "$prefix/share/dcservo/scenarios/paper/case-1-1.toml" --out out --quiet
grep -q '"rms_error_deg"' out/summary.json || { echo "dcservo run wrote no figures"; exit 1; }
# A stand-in Python records the PYTHONPATH dcservo gives it for `-m dcservo.plot`.
printf '#!/bin/sh\nprintf "%%s" "$PYTHONPATH" > "%s/pythonpath.txt"\n' "$work" > fake-python && chmod +x fake-python
"$exe" paper --duration 0.01 --out paper --quiet --python "$work/fake-python"
given=$(cat pythonpath.txt)
[ -f "$given/dcservo/plot.py" ] || { echo "plotting code not found: '$given'"; exit 1; }
case "$given" in "$prefix"/*) ;; *) echo "plotting code taken from $given, not from $prefix"; exit 1 ;; esac
pydir=$(dirname "$(find "$prefix" -path '*-packages/dcservo/__init__.py')")
ls "$pydir"/_dcservo*.so > /dev/null 2>&1 || { echo "no compiled module in $pydir"; exit 1; }
PYTHONPATH=$(dirname "$pydir") /usr/bin/python3 -c "import dcservo; assert dcservo.__file__.startswith('$pydir'), dcservo.__file__; print('deb ok', dcservo.__version__)"
