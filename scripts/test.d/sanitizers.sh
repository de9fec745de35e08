#!/usr/bin/env bash
# CI stage: the whole C++ test suite built with clang and
# -fsanitize=address,undefined -fno-sanitize-recover=all in the build that
# scripts/sanitized-build.sh configures (shared with fuzz.sh: after it, as in
# scripts/test.sh, libdcservo is compiled already), run with CTest without the install
# label (installing and building a consumer checks packaging, which the main
# suite does); appends "PASSED FAILED" to $DCSERVO_TEST_TALLY via tally_ctest.
set -uo pipefail
cd "$(dirname "$0")/../.."
tally=${DCSERVO_TEST_TALLY:-/dev/null}
build=$(bash scripts/sanitized-build.sh) || { echo "0 1" >> "$tally"; exit 1; }
# build only the test executables and the CLI they call; the tests as the one
# target dcservo_tests (tests/CMakeLists.txt): make builds the targets named on
# one command line one after another, so naming each test compiled one at a time
if ! cmake --build "$build" -j"$(nproc)" --target dcservo_cli dcservo_tests > "$build/build.log" 2>&1; then
  grep -E "error" "$build/build.log" | head -40; echo "0 1" >> "$tally"; exit 1
fi
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
ctest --test-dir "$build" -LE install --output-on-failure -j"$(nproc)" --timeout 1800 > "$build/ctest.log" 2>&1 || status=1
grep -vE "^ +[0-9]+/[0-9]+ Test +#[0-9]+: .* Passed|^ +Start +[0-9]+: " "$build/ctest.log" | tail -60
if declare -F tally_ctest > /dev/null; then tally_ctest "$build/ctest.log"; else
  line=$(grep -E "tests passed, [0-9]+ tests? failed out of [0-9]+" "$build/ctest.log" | tail -1); echo "${line:-no summary}"; fi
exit $status
