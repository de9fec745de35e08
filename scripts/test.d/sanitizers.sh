#!/usr/bin/env bash
# CI stage: the whole C++ test suite built with clang and
# -fsanitize=address,undefined -fno-sanitize-recover=all in its own build
# folder (Python, benchmarks and examples off; libdcservo static, so that every
# object links the sanitizer runtime of the executable; -O1 with line tables
# only, which the sanitizers' reports need and which compiles in about half the
# time of -O2 -g), run with CTest without the install label (installing and
# building a consumer checks packaging, which the main suite does); appends
# "PASSED FAILED" to $DCSERVO_TEST_TALLY via tally_ctest.
set -uo pipefail
cd "$(dirname "$0")/../.."
build=build-sanitizers
tally=${DCSERVO_TEST_TALLY:-/dev/null}
flags="-O1 -gline-tables-only -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
mkdir -p "$build"
if ! CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DDCSERVO_BUILD_TESTS=ON \
     -DDCSERVO_BUILD_PYTHON=OFF -DDCSERVO_BUILD_BENCHMARKS=OFF -DDCSERVO_BUILD_FUZZERS=OFF -DDCSERVO_BUILD_EXAMPLES=OFF \
     -DDCSERVO_SHARED_LIBS=OFF \
     -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$build/configure.log" 2>&1; then
  tail -40 "$build/configure.log"; echo "0 1" >> "$tally"; exit 1
fi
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
