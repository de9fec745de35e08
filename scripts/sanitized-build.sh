#!/usr/bin/env bash
# Configures the one clang build that the stages fuzz.sh and sanitizers.sh
# share (scripts/test.d/), so that libdcservo is compiled once for both:
#   bash scripts/sanitized-build.sh  -> prints the build folder's absolute path; exit 1 on a configure error
# Every object: -fsanitize=address,undefined -fno-sanitize-recover=all, -O1 with
# line tables only (which the sanitizers' reports need, and which compiles in
# about half the time of -O2 -g). libdcservo static, so that every executable
# links its own sanitizer runtime. With DCSERVO_BUILD_FUZZERS the library also
# carries libFuzzer's coverage instrumentation (fuzz/CMakeLists.txt), so the
# loader's own code guides the fuzzer; the tests link it like any other
# library. Python, benchmarks and examples are off.
set -uo pipefail
cd "$(dirname "$0")/.." > /dev/null || exit 1
build=build-sanitizers
flags="-O1 -gline-tables-only -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
mkdir -p "$build"
if ! CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DDCSERVO_BUILD_TESTS=ON \
     -DDCSERVO_BUILD_FUZZERS=ON -DDCSERVO_BUILD_PYTHON=OFF -DDCSERVO_BUILD_BENCHMARKS=OFF -DDCSERVO_BUILD_EXAMPLES=OFF \
     -DDCSERVO_SHARED_LIBS=OFF \
     -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$build/configure.log" 2>&1; then
  tail -40 "$build/configure.log" >&2; exit 1
fi
echo "$PWD/$build"
