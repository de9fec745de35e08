#!/usr/bin/env bash
# CI stage: the Cortex-M4F firmware (examples/embedded). Builds it with
# cmake/arm-none-eabi.cmake, checks with arm-none-eabi-nm that the image holds
# no allocator (malloc, _malloc_r, free, _free_r, calloc, realloc, operator
# new/delete) and no robust-estimator code (the paper controller names
# PaperEstimator, estimator.hpp), prints text/data/bss, runs it under qemu-system-arm
# (mps2-an386, semihosting, 120 s timeout), builds the same loop for the host
# in float and compares every figure: |fw − host| ≤ 1e-5·|host| (the two are
# expected to be bit-identical: same IEEE float arithmetic, no FMA
# contraction, no libm call in case 1-1's loop; the bits are printed too).
# Appends "PASSED FAILED" (checks) to $DCSERVO_TEST_TALLY; exits non-zero on failure.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
arm=build/embedded-arm
host=build/embedded-host
mkdir -p build
passed=0
failed=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then echo "  ok   $name"; passed=$((passed + 1)); else echo "  FAIL $name"; failed=$((failed + 1)); fi
}

build_firmware() {
  cmake -S examples/embedded -B "$arm" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/arm-none-eabi.cmake" \
    -DCMAKE_BUILD_TYPE=Release > "$arm.configure.log" 2>&1 &&
    cmake --build "$arm" > "$arm.build.log" 2>&1 || { tail -30 "$arm.configure.log" "$arm.build.log"; return 1; }
  grep -A2 "text" "$arm.build.log" | grep -E "text|servo_firmware" || arm-none-eabi-size "$arm/servo_firmware.elf"
}
no_allocator() {
  local found
  found=$(arm-none-eabi-nm -C "$arm/servo_firmware.elf" |
    grep -E " (malloc|_malloc_r|free|_free_r|calloc|_calloc_r|realloc|_realloc_r|operator new|operator delete)\b" || true)
  [[ -z "$found" ]] || { echo "allocator symbols in the image:"; echo "$found"; return 1; }
}
no_robust_code() {  # the paper-only controller instantiates no robust estimator (issue #23)
  local found
  found=$(arm-none-eabi-nm -C "$arm/servo_firmware.elf" | grep -E "Robust|dcservo::robust::" || true)
  [[ -z "$found" ]] || { echo "robust estimator symbols in the paper firmware:"; echo "$found"; return 1; }
}
run_qemu() {
  timeout 120 qemu-system-arm -M mps2-an386 -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -kernel "$arm/servo_firmware.elf" > build/embedded-qemu.txt 2>&1
  local rc=$?
  cat build/embedded-qemu.txt
  [[ $rc -eq 0 ]] && [[ $(grep -c "^case-1-1 " build/embedded-qemu.txt) -eq 2 ]]
}
run_host() {
  { cmake -S examples/embedded -B "$host" -DCMAKE_BUILD_TYPE=Release > "$host.configure.log" 2>&1 &&
    cmake --build "$host" > "$host.build.log" 2>&1; } || { tail -30 "$host.configure.log" "$host.build.log"; return 1; }
  "$host/servo_host" > build/embedded-host.txt && cat build/embedded-host.txt
}
compare() {
  awk -v tol=1e-5 '
    FNR == 1 { file++ }
    /^case-1-1 / { for (n = 4; n <= NF; n++) { split($n, kv, "="); split(kv[2], vb, "/");
                     key = $3 "." kv[1]; value[file, key] = vb[1]; bits[file, key] = vb[2]; keys[key] = 1 } }
    END {
      bad = 0; same = 0; total = 0
      for (key in keys) {
        total++
        if (!((1, key) in value) || !((2, key) in value)) { print "  missing " key; bad++; continue }
        a = value[1, key] + 0; b = value[2, key] + 0; d = a - b; if (d < 0) d = -d; m = b < 0 ? -b : b
        if (bits[1, key] == bits[2, key]) same++
        if (d > tol * m) { printf "  %s: firmware %s host %s\n", key, value[1, key], value[2, key]; bad++ }
      }
      printf "  %d figures, %d bit-identical, %d outside tolerance %s\n", total, same, bad, tol
      exit (bad > 0 || total < 12)
    }' build/embedded-qemu.txt build/embedded-host.txt
}

echo "-- firmware (arm-none-eabi, Cortex-M4F, float)"
if check "firmware builds" build_firmware; then
  check "no allocator in the image (arm-none-eabi-nm)" no_allocator
  check "no robust estimator code in the image (arm-none-eabi-nm)" no_robust_code
  check "runs under qemu-system-arm mps2-an386" run_qemu
else
  failed=$((failed + 3))
fi
echo "-- host float build of the same loop"
if check "host build runs" run_host && [[ -s build/embedded-qemu.txt ]]; then
  check "firmware figures agree with host (rel. 1e-5)" compare
else
  failed=$((failed + 1))
fi
echo "$passed $failed" >> "${DCSERVO_TEST_TALLY:-/dev/null}"
echo "embedded: $passed passed, $failed failed"
((failed == 0))
