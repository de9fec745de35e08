#!/usr/bin/env bash
# CI stage: the API reference with Debian's tools, every warning an error.
#   C++:    doxygen docs/api/Doxyfile (include/dcservo)       -> build/docs/api/cpp/html
#   Python: sphinx-build -W, autodoc of the module dcservo     -> build/docs/api/python
# Sphinx imports the main build's module (build/python); the stage builds it
# if the main suite did not. Appends "PASSED FAILED" to $DCSERVO_TEST_TALLY.
set -uo pipefail
cd "$(dirname "$0")/../.."
out=build/docs/api
passed=0
failed=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then echo "  ok   $name"; passed=$((passed + 1)); else echo "  FAIL $name"; failed=$((failed + 1)); fi
}
doxygen_html() {
  rm -rf "$out/cpp" && mkdir -p "$out/cpp" &&
    OUTPUT=$out/cpp doxygen docs/api/Doxyfile > "$out/doxygen.log" 2>&1
  local rc=$?
  sed 's/^/    /' "$out/doxygen.log" | head -40
  [[ $rc -eq 0 && ! -s $out/doxygen.log && -f $out/cpp/html/index.html ]]
}
sphinx_html() {
  if ! ls build/python/dcservo/_dcservo*.so > /dev/null 2>&1; then
    cmake --build build -j"$(nproc)" --target dcservo_python > "$out/module-build.log" 2>&1 ||
      { tail -20 "$out/module-build.log"; return 1; }
  fi
  rm -rf "$out/python"
  PYTHONPATH=$PWD/build/python PYTHONDONTWRITEBYTECODE=1 MPLBACKEND=Agg \
    /usr/bin/python3 -m sphinx -W --keep-going -q -b html -d "$out/python-doctrees" docs/api/python "$out/python" \
    > "$out/sphinx.log" 2>&1
  local rc=$?
  sed 's/^/    /' "$out/sphinx.log" | head -40
  [[ $rc -eq 0 && -f $out/python/index.html ]]
}
mkdir -p "$out"
start=$SECONDS
echo "-- API reference (doxygen, sphinx; warnings are errors)"
check "doxygen include/dcservo: no warnings" doxygen_html
check "sphinx autodoc dcservo: no warnings" sphinx_html
echo "-- docs stage: $((SECONDS - start)) s ($out/cpp/html/index.html, $out/python/index.html)"
echo "$passed $failed" >> "${DCSERVO_TEST_TALLY:-/dev/null}"
((failed == 0))
