#!/usr/bin/env bash
# CI stage: the Debian packages (docs/packaging.md). Reuses the main build
# (build/): reconfigures it for the Debian layout (prefix /usr, multiarch
# libdir, /usr/lib/python3/dist-packages), rebuilds the tool and the Python
# module (one file recompiles: src/os/install_paths.cpp; the rest relinks),
# writes the four .debs with `cpack -G DEB` and checks them:
#   lintian reports no error (its warnings are printed; docs/packaging.md lists them),
#   the Depends computed by dpkg-shlibdeps: the library's name toml++ and not
#   NLopt (the lab library's dependency, docs/packaging.md), the tool's name NLopt,
#   unpacked with `dpkg-deb -x` into a scratch root: `dcservo run` writes
#   summary.json, `dcservo paper --duration 2 --no-plots` runs, the plotting code
#   `dcservo paper` hands to Python is the unpacked one, the Python package
#   imports from there and finds its scenarios (dcservo.data_path),
#   `apt-get install --simulate ./*.deb` resolves (nothing is installed).
# The main build's install settings are restored at the end.
# Appends "PASSED FAILED" (checks) to $DCSERVO_TEST_TALLY; exits non-zero on failure.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
build=build
work=$root/build/packages
passed=0
failed=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then echo "  ok   $name"; passed=$((passed + 1)); else echo "  FAIL $name"; failed=$((failed + 1)); fi
}
finish() {
  echo "$passed $failed" >> "${DCSERVO_TEST_TALLY:-/dev/null}"
  ((failed == 0))
  exit
}
cache() { sed -n "s/^$1:[A-Z]*=//p" "$build/CMakeCache.txt"; }

if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_TESTS=ON > "$work.configure.log" 2>&1 ||
    { cat "$work.configure.log"; failed=1; finish; }
fi
old_prefix=$(cache CMAKE_INSTALL_PREFIX)
old_libdir=$(cache CMAKE_INSTALL_LIBDIR)
old_pydir=$(cache DCSERVO_INSTALL_PYTHONDIR)
restore() {
  cd "$root" || return
  cmake -S . -B "$build" -DCMAKE_INSTALL_PREFIX:PATH="$old_prefix" -DCMAKE_INSTALL_LIBDIR:PATH="$old_libdir" \
    -DDCSERVO_INSTALL_PYTHONDIR:STRING="$old_pydir" > "$work.restore.log" 2>&1 &&
    cmake --build "$build" -j"$(nproc)" --target dcservo_cli dcservo_python > "$work.restore-build.log" 2>&1 ||
    { echo "could not restore $build's install settings:"; tail -20 "$work.restore.log" "$work.restore-build.log"; }
}
trap restore EXIT
multiarch=$(dpkg-architecture -qDEB_HOST_MULTIARCH)
rm -rf "$work" && mkdir -p "$work"

build_debs() {
  cmake -S . -B "$build" -DCMAKE_INSTALL_PREFIX:PATH=/usr -DCMAKE_INSTALL_LIBDIR:PATH="lib/$multiarch" \
    -DDCSERVO_INSTALL_PYTHONDIR:STRING=lib/python3/dist-packages > "$work/configure.log" 2>&1 &&
    cmake --build "$build" -j"$(nproc)" --target dcservo_cli dcservo_python > "$work/build.log" 2>&1 &&
    (cd "$build" && cpack -G DEB -B "$work/cpack") > "$work/cpack.log" 2>&1 ||
    { tail -30 "$work/configure.log" "$work/build.log" "$work/cpack.log" 2>/dev/null; return 1; }
  mkdir -p "$work/debs" && mv "$work"/cpack/*.deb "$work/debs/" &&
    ls "$work/debs" && [[ $(ls "$work"/debs/*.deb | wc -l) -eq 4 ]]
}
run_lintian() {
  lintian --fail-on error --no-tag-display-limit "$work"/debs/*.deb > "$work/lintian.txt" 2>&1
  local rc=$?
  sed 's/^/    /' "$work/lintian.txt"
  echo "    lintian: $(grep -c '^E:' "$work/lintian.txt") errors, $(grep -c '^W:' "$work/lintian.txt") warnings"
  return $rc
}
depends() {
  local lib deps tool
  lib=$(ls "$work"/debs/libdcservo[0-9]*.deb)
  deps=$(dpkg-deb -f "$lib" Depends)
  tool=$(dpkg-deb -f "$(ls "$work"/debs/dcservo_*.deb)" Depends)
  echo "    $(basename "$lib"): Depends: $deps"
  echo "    dcservo: Depends: $tool"
  echo "    libdcservo-dev: Depends: $(dpkg-deb -f "$work"/debs/libdcservo-dev_*.deb Depends)"
  [[ $deps == *libtomlplusplus* && $deps != *libnlopt* && $deps == *libstdc++6* && $tool == *libnlopt* ]]
}
unpack() {
  local deb
  for deb in "$work"/debs/*.deb; do dpkg-deb -x "$deb" "$work/root" || return 1; done
  [[ -x $work/root/usr/bin/dcservo ]]
}
from_root() (  # the unpacked tool and module, as an installed system would see them (a subshell)
  usr=$work/root/usr
  mkdir -p "$work/run" && cd "$work/run" || return 1
  export LD_LIBRARY_PATH=$usr/lib/$multiarch PYTHONPATH=$usr/lib/python3/dist-packages
  unset DCSERVO_PYTHON_PATH
  "$usr/bin/dcservo" run "$usr/share/dcservo/scenarios/paper/case-1-1.toml" --out out --quiet &&
    grep -q '"rms_error_deg"' out/summary.json || { echo "    dcservo run wrote no figures"; return 1; }
  "$usr/bin/dcservo" paper --duration 2 --no-plots --out paper > paper.log 2>&1 ||
    { tail -20 paper.log; return 1; }
  # A stand-in Python records the PYTHONPATH dcservo gives it for `-m dcservo.plot`.
  printf '#!/bin/sh\nprintf "%%s" "$PYTHONPATH" > "%s/pythonpath.txt"\n' "$PWD" > fake-python && chmod +x fake-python
  "$usr/bin/dcservo" paper --duration 0.01 --out paper-plots --quiet --python "$PWD/fake-python" || return 1
  given=$(cat pythonpath.txt)
  [[ -f $given/dcservo/plot.py && $given == "$usr"/* ]] || { echo "    plotting code taken from '$given'"; return 1; }
  /usr/bin/python3 - "$usr" <<'PY'
import sys
import dcservo
usr = sys.argv[1]
assert dcservo.__file__.startswith(usr + "/lib/python3/dist-packages/dcservo/"), dcservo.__file__
case = dcservo.data_path("examples/lab-motor.toml")
assert str(case).startswith(usr + "/share/dcservo/"), case
r = dcservo.run(dcservo.data_path("scenarios/paper/case-2-2.toml"))
print("    python3-dcservo", dcservo.__version__, "ran", [c.name for c in r], "from", dcservo.__file__)
PY
)
simulate_install() {
  (cd "$work/debs" && apt-get install --simulate -q ./*.deb) > "$work/apt.txt" 2>&1
  local rc=$?
  grep -E "^(Inst|Conf)|^E:" "$work/apt.txt" | sed 's/^/    /'
  return $rc
}

echo "-- Debian packages from the main build (prefix /usr)"
start=$SECONDS
if check "cpack -G DEB writes the four packages" build_debs; then
  check "lintian: no errors" run_lintian
  check "shlibdeps: the library's Depends name libtomlplusplus, libstdc++6, not libnlopt; the tool's libnlopt" depends
  if check "dpkg-deb -x into a scratch root" unpack; then
    check "the unpacked dcservo and python3-dcservo run (paper --duration 2)" from_root
  else
    failed=$((failed + 1))
  fi
  check "apt-get install --simulate ./*.deb" simulate_install
else
  failed=$((failed + 4))
fi
echo "-- packages stage: $((SECONDS - start)) s"
finish
