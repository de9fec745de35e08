#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: the main CTest suite
# (C++ and Python), then each extra stage in scripts/test.d/ (sanitizers,
# fuzzing, firmware under QEMU, ...). Prints one closing line
# "tests: N passed, M failed" and exits non-zero if anything failed.
set -uo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh --all || exit 1

export DCSERVO_TEST_TALLY
DCSERVO_TEST_TALLY=$(mktemp)
jobs=$(nproc)

# tally_ctest LOGFILE: adds a CTest run's counts to the tally.
tally_ctest() {
  local line total failed
  line=$(grep -E "tests passed, [0-9]+ tests? failed out of [0-9]+" "$1" | tail -1)
  if [[ -z "$line" ]]; then echo "0 1" >> "$DCSERVO_TEST_TALLY"; return; fi
  total=$(sed -E 's/.*out of ([0-9]+).*/\1/' <<<"$line")
  failed=$(sed -E 's/.* ([0-9]+) tests? failed.*/\1/' <<<"$line")
  echo "$((total - failed)) $failed" >> "$DCSERVO_TEST_TALLY"
}
export -f tally_ctest

status=0
echo "== main suite (Release) =="
mkdir -p build
if ! cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DDCSERVO_BUILD_TESTS=ON > build/configure.log 2>&1; then
  cat build/configure.log; status=1; echo "0 1" >> "$DCSERVO_TEST_TALLY"
elif ! cmake --build build -j"$jobs" > build/build.log 2>&1; then
  grep -E "error" build/build.log | head -40; tail -40 build/build.log; status=1; echo "0 1" >> "$DCSERVO_TEST_TALLY"
else
  ctest --test-dir build --output-on-failure -j"$jobs" --timeout 900 > build/ctest.log 2>&1 || status=1
  grep -vE "^ +[0-9]+/[0-9]+ Test +#[0-9]+: .* Passed|^ +Start +[0-9]+: " build/ctest.log
  tally_ctest build/ctest.log
fi

for stage in scripts/test.d/*.sh; do
  [[ -e "$stage" ]] || continue
  echo "== stage $(basename "$stage") =="
  bash "$stage" || { echo "stage $(basename "$stage") failed"; status=1; }
done

passed=0; failed=0
while read -r p f; do passed=$((passed + p)); failed=$((failed + f)); done < "$DCSERVO_TEST_TALLY"
rm -f "$DCSERVO_TEST_TALLY"
((failed > 0)) && status=1
echo "tests: $passed passed, $failed failed"
exit $status
