#!/usr/bin/env bash
# CI stage: the boards of docs/hardware.md "Your board" (docs/model.md §18).
# - Builds the Arduino sketch (firmware/arduino/dcservo_board, make with
#   Debian's arduino core and avr-gcc), the simavr harness and dcservo.
# - The harness's protocol conformance checks on the unmodified .elf
#   (avr_board_harness check: every message type, refusals, garbage,
#   watchdog, B, rebind, no lost count at the motor's top speed), and its
#   refusal of a scenario that is not this board (another supply, other
#   counts per output turn).
# - For scenarios/boards/pid-sine-3s.toml and smc-robust-sine-3s.toml:
#   `dcservo run` (the simulation), `dcservo rt --lockstep` through the
#   simulated Arduino (harness serve on a pty), and processor in the loop
#   (examples/embedded servo_pil.elf under qemu-system-arm -icount shift=0
#   against `dcservo virtual-motor --lockstep --listen tcp://127.0.0.1:PORT`).
#   Every RMS error compared is from the measured angle (rt and PIL have no
#   true angle; the simulation's is computed from its series the same way).
#   Checks (counted): rt completes through the simulated Arduino with no lost
#   answer, no encoder count lost against the plant's true angle, the RMS
#   error below 3 × the simulation's (a loop that works), the scenario's
#   [driver] delay_s within 10 % of the delay the harness measures (from the
#   S line's last byte to the bridge's new voltage); PIL (served and compared
#   with the scenario's ideal line, delay_s = 0: on a board that runs the
#   controller no line sits between it and the bridge) completes and its
#   figures equal those of the same float loop built for the host
#   (servo_pil_host, the voltage rounded to mV as the line carries it, then
#   the scenario's [driver] from the simulation's resolved keys).
#   Issue 28's criteria (Arduino RMS ≤ 1.5 × simulation, PIL within 2 %) are
#   measured and printed as "met"/"NOT MET", recorded in summary.json
#   ("criteria"), not counted: the simulation has the board's 8-bit PWM and
#   line delay (the scenarios' [driver]). The Arduino's ratio to the same
#   simulation with an ideal line (delay_s = 0) is printed and recorded
#   beside it (docs/hardware.md "Known limits").
# - Kill test: SIGKILL of `dcservo rt` mid-run on scenarios/boards/
#   pid-ramp-kill.toml (a ramp: the last command is a nonzero voltage
#   whenever the kill lands; on the sine a kill near a reversal leaves 0 V
#   commanded, and then nothing shows the watchdog); the simulated board's PWM
#   is 0 V 50-51.5 ms of simulated time after the last byte of its last V
#   line (the 50 ms watchdog, checked on the 1.024 ms timer tick, after the
#   line is parsed).
# Writes build/boards/summary.json; appends "PASSED FAILED" to $DCSERVO_TEST_TALLY.
set -uo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
out=build/boards
mkdir -p "$out"
passed=0
failed=0
check() {  # check NAME COMMAND...
  local name=$1; shift
  if "$@"; then echo "  ok   $name"; passed=$((passed + 1)); else echo "  FAIL $name"; failed=$((failed + 1)); fi
}
py=/usr/bin/python3
start=$(date +%s)
elf=$out/avr/dcservo_board.elf
harness=build/avr_board_harness
dcservo=build/dcservo

build_sketch() {
  make -C firmware/arduino/dcservo_board BUILD="$root/$out/avr" > "$out/sketch.build.log" 2>&1 ||
    { tail -30 "$out/sketch.build.log"; return 1; }
  grep -A1 "text" "$out/sketch.build.log" | tail -2
  ! avr-nm -C "$elf" | grep -qE " (malloc|free|realloc|calloc|operator new)\b"
}
build_host() {
  if [[ ! -f build/CMakeCache.txt ]]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > "$out/configure.log" 2>&1 || { tail -20 "$out/configure.log"; return 1; }
  else
    cmake build > "$out/configure.log" 2>&1 || { tail -20 "$out/configure.log"; return 1; }
  fi
  cmake --build build -j"$(nproc)" --target dcservo_cli avr_board_harness > "$out/host.build.log" 2>&1 ||
    { grep -E "error" "$out/host.build.log" | head -20; return 1; }
}
build_pil() {
  cmake -S examples/embedded -B "$out/arm" -DCMAKE_TOOLCHAIN_FILE="$root/cmake/arm-none-eabi.cmake" \
    -DCMAKE_BUILD_TYPE=Release > "$out/arm.configure.log" 2>&1 &&
    cmake --build "$out/arm" --target servo_pil > "$out/arm.build.log" 2>&1 || { tail -20 "$out/arm.build.log"; return 1; }
  cmake -S examples/embedded -B "$out/host" -DCMAKE_BUILD_TYPE=Release > "$out/host.configure.log" 2>&1 &&
    cmake --build "$out/host" --target servo_pil_host > "$out/pil-host.build.log" 2>&1 || { tail -20 "$out/pil-host.build.log"; return 1; }
  ! arm-none-eabi-nm -C "$out/arm/servo_pil.elf" | grep -qE " (malloc|_malloc_r|free|_free_r|calloc|realloc|operator new|operator delete)\b"
}
conformance() {
  "$harness" check scenarios/boards/pid-sine-3s.toml "$elf" > "$out/conformance.txt" 2>&1
  local rc=$?
  cat "$out/conformance.txt"
  local p f
  p=$(grep -c "^  ok " "$out/conformance.txt")
  f=$(grep -c "^  FAIL " "$out/conformance.txt")
  passed=$((passed + p))
  failed=$((failed + f))
  [[ $rc -eq 0 && $p -gt 0 ]]
}
# refuses_other_board: the harness refuses, before the board starts, a scenario that is not this
# board: another [driver] supply, and other counts per output turn (a motor-side encoder, N = 2).
refuses_other_board() {
  printf 'extends = "%s"\n[driver]\nsupply_voltage_v = 24.0\npwm_bits = 8\n' "$root/scenarios/boards/pid-sine-3s.toml" > "$out/other-supply.toml"
  printf 'extends = "%s"\n[plant]\ngear_ratio = 2.0\n[sensor]\nmodel = "encoder"\nmount = "motor"\n' "$root/scenarios/boards/pid-sine-3s.toml" > "$out/other-counts.toml"
  ! "$harness" check "$out/other-supply.toml" "$elf" > "$out/other-supply.txt" 2>&1 &&
    grep -q "not this board's bridge" "$out/other-supply.txt" &&
    ! "$harness" check "$out/other-counts.toml" "$elf" > "$out/other-counts.txt" 2>&1 &&
    grep -q "4096 counts per output turn, this board counts 2048" "$out/other-counts.txt" ||
    { cat "$out/other-supply.txt" "$out/other-counts.txt"; return 1; }
}
json() {  # json FILE EXPR  (EXPR in Python over j)
  "$py" -c "import json,sys; j=json.load(open(sys.argv[1])); print($2)" "$1"
}
wait_for() {  # wait_for SECONDS COMMAND...
  local n=$(($1 * 10)); shift
  while ((n-- > 0)); do "$@" && return 0; sleep 0.1; done
  return 1
}
# simulate NAME SCENARIO: dcservo run → $out/sim-NAME/, and the simulation's RMS error from the
# *measured* angle (θ_ref − θ_meas of its series) → $out/sim-NAME.measured_rms_error_deg: the
# quantity rt and PIL report (they have no true angle), where summary.json's rms_error_deg uses
# the true angle (docs/scenario.md, figures).
simulate() {
  "$dcservo" run "$2" --out "$out/sim-$1" > "$out/sim-$1.log" 2>&1 || { cat "$out/sim-$1.log"; return 1; }
  "$py" - "$out/sim-$1" <<'PY' > "$out/sim-$1.measured_rms_error_deg"
import csv, glob, math, sys
rows = list(csv.DictReader(open(sorted(glob.glob(sys.argv[1] + "/*.csv"))[0])))
e = [float(r["theta_ref_rad"]) - float(r["theta_meas_rad"]) for r in rows]
print(repr(math.degrees(math.sqrt(sum(x * x for x in e) / len(e)))))
PY
}
sim_rms() { cat "$out/sim-$1.measured_rms_error_deg"; }
# driver_args NAME: the simulation's resolved [driver] as servo_pil_host's SUPPLY_V PWM_BITS DELAY_S
driver_args() {
  json "$out/sim-$1/summary.json" \
    "' '.join(str(j['provenance']['resolved_scenario']['driver'][k]) for k in ('supply_voltage_v', 'pwm_bits', 'delay_s'))"
}
# through_arduino NAME SCENARIO [KILL_AFTER_S]: harness serve + dcservo rt --lockstep
through_arduino() {
  local name=$1 scenario=$2 kill_after=${3:-} link=$root/$out/avr-$1.tty
  rm -rf "$out/avr-$name" "$link"
  "$harness" serve "$scenario" "$elf" --link "$link" --summary "$out/avr-$name.harness.json" > "$out/avr-$name.harness.log" 2>&1 &
  local hp=$!
  wait_for 20 test -L "$link" || { kill "$hp"; cat "$out/avr-$name.harness.log"; return 1; }
  "$dcservo" rt "$scenario" --lockstep --hardware "serial://$link?baud=1000000" --out "$out/avr-$name" \
    --no-realtime --no-plots --quiet --hello-timeout 10 > "$out/avr-$name.rt.log" 2>&1 &
  local rp=$!
  if [[ -n "$kill_after" ]]; then  # KILL_AFTER_S of wall clock after the first voltage command
    wait_for 60 grep -q "first voltage command" "$out/avr-$name.harness.log"
    sleep "$kill_after"
    kill -KILL "$rp" 2> /dev/null
  fi
  wait "$rp"
  local rc=$?
  wait "$hp" || { cat "$out/avr-$name.harness.log"; return 1; }
  if [[ -n "$kill_after" ]]; then [[ $rc -eq 137 ]] || { echo "  rt was not killed (status $rc)"; return 1; }; return 0; fi
  [[ $rc -eq 0 ]] || { cat "$out/avr-$name.rt.log"; return 1; }
}
# pil NAME SCENARIO WHICH PORT: virtual-motor (tcp) + QEMU servo_pil.elf
pil() {
  local name=$1 scenario=$2 which=$3 port=$4
  "$dcservo" virtual-motor "$scenario" --lockstep --listen "tcp://127.0.0.1:$port" --no-realtime --idle-timeout 30 \
    > "$out/pil-$name.vm.log" 2>&1 &
  local vp=$!
  wait_for 20 grep -q "listening on" "$out/pil-$name.vm.log" || { kill "$vp"; cat "$out/pil-$name.vm.log"; return 1; }
  timeout 240 qemu-system-arm -M mps2-an386 -nographic -monitor none -icount shift=0 \
    -serial "tcp:127.0.0.1:$port" -semihosting-config "enable=on,target=native,arg=pil,arg=$which" \
    -kernel "$out/arm/servo_pil.elf" > "$out/pil-$name.txt" 2>&1
  local rc=$?
  wait "$vp"
  cat "$out/pil-$name.txt"
  [[ $rc -eq 0 ]] && grep -q "^pil " "$out/pil-$name.txt"
}
pil_field() { sed -nE "s/.* $2=([^ ]+).*/\1/p" "$out/pil-$1.txt" | head -1; }
within() {  # within A B RATIO: A ≤ RATIO·B
  "$py" -c "import sys; a,b,r=map(float,sys.argv[1:]); print(f'    {a:.4f} vs {b:.4f}: ratio {a/b:.4f} (limit {r})'); sys.exit(0 if a <= r*b else 1)" "$1" "$2" "$3"
}
close_to() {  # close_to A B REL: |A − B| ≤ REL·B
  "$py" -c "import sys; a,b,r=map(float,sys.argv[1:]); print(f'    {a:.7g} vs {b:.7g}: {100*(a-b)/b:+.3f} % (limit ±{100*r:g} %)'); sys.exit(0 if abs(a-b) <= r*b else 1)" "$1" "$2" "$3"
}
criteria=$out/criteria.txt
: > "$criteria"
criterion() {  # criterion NAME COMMAND...: measured and printed, not counted
  local name=$1; shift
  if "$@"; then echo "  met     $name"; echo "$name|met" >> "$criteria"; else echo "  NOT MET $name"; echo "$name|not met" >> "$criteria"; fi
}

echo "-- build"
ok_sketch=0; ok_host=0; ok_pil=0
check "sketch builds (avr-gcc, Debian arduino core), no allocator" build_sketch && ok_sketch=1
check "dcservo and the simavr harness build" build_host && ok_host=1
check "PIL firmware builds (arm-none-eabi), no allocator" build_pil && ok_pil=1
if ((ok_sketch && ok_host)); then
  echo "-- protocol conformance of the sketch under simavr"
  check "conformance checks (avr_board_harness check)" conformance
  check "the harness refuses a scenario that is not this board (supply, counts per output turn)" refuses_other_board
fi

declare -A scenario=([pid]=scenarios/boards/pid-sine-3s.toml [smc]=scenarios/boards/smc-robust-sine-3s.toml)
free_port() { "$py" -c "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); print(s.getsockname()[1])"; }
declare -A port=([pid]=$(free_port) [smc]=$(free_port))
for c in pid smc; do
  echo "-- $c: ${scenario[$c]}"
  ((ok_host)) || { failed=$((failed + 1)); continue; }
  check "$c: dcservo run (simulation)" simulate "$c" "${scenario[$c]}" || continue
  sim=$(sim_rms "$c")
  # For information: the same simulation with an ideal line ([driver] delay_s = 0).
  printf 'extends = "%s"\n[driver]\ndelay_s = 0.0\n' "$root/${scenario[$c]}" > "$out/$c-no-delay.toml"
  simulate "$c-no-delay" "$out/$c-no-delay.toml" || echo "    (the simulation without the delay failed)"
  if ((ok_sketch)); then
    if check "$c: dcservo rt --lockstep through the simulated Arduino" through_arduino "$c" "${scenario[$c]}"; then
      avr=$(json "$out/avr-$c/summary.json" "j['figures']['rms_error_deg']")
      check "$c: every answer arrived (link.lost = 0, 1500 samples)" \
        test "$(json "$out/avr-$c/summary.json" "int(j['link']['lost'] == 0 and j['timing']['samples'] == 1500)")" = 1
      check "$c: Arduino RMS error below 3x the simulation's (the loop works)" within "$avr" "$sim" 3
      criterion "$c: Arduino RMS error within 1.5x of the simulation" within "$avr" "$sim" 1.5
      check "$c: the scenario's [driver] delay_s is the board's (within 10 % of the mean the harness measures)" \
        close_to "$(json "$out/avr-$c.harness.json" "j['scenario_delay_ms']")" "$(json "$out/avr-$c.harness.json" "j['command_delay_mean_ms']")" 0.10
      echo "    with an ideal line (delay_s = 0) the simulation gives $(sim_rms "$c-no-delay")°: $("$py" -c "import sys; print(f'{float(sys.argv[1]) / float(sys.argv[2]):.4f}')" "$avr" "$(sim_rms "$c-no-delay")")x"
      check "$c: no encoder count lost against the true angle (every sample)" \
        test "$(json "$out/avr-$c.harness.json" "int(j['encoder_mismatches'] == 0 and j['encoder_max_lag_counts'] <= 1 and j['samples'] >= 1500)")" = 1
    fi
  fi
  # PIL: the controller runs on the board that drives the bridge, so no serial line sits between
  # them: the virtual motor serves the scenario with an ideal line, and PIL is compared with that.
  if ((ok_pil)); then
    if check "$c: processor in the loop (QEMU, icount)" pil "$c" "$out/$c-no-delay.toml" "$c" "${port[$c]}"; then
      "$out/host/servo_pil_host" "$c" $(driver_args "$c-no-delay") > "$out/pil-host-$c.txt"
      check "$c: PIL figures equal the host float build of the same loop (rel. 1e-6)" \
        close_to "$(pil_field "$c" rms_error_deg)" "$(sed -nE 's/.* rms_error_deg=([^ ]+).*/\1/p' "$out/pil-host-$c.txt")" 1e-6
      criterion "$c: PIL RMS error within 2 % of the simulation" close_to "$(pil_field "$c" rms_error_deg)" "$(sim_rms "$c-no-delay")" 0.02
      # For information: PIL's float loop (its host build, equal to it above) served with the line's delay.
      "$out/host/servo_pil_host" "$c" $(driver_args "$c") > "$out/pil-host-$c-delayed.txt"
      echo "    served with the line's delay, PIL's float loop (host build) against the delayed simulation:"
      close_to "$(sed -nE 's/.* rms_error_deg=([^ ]+).*/\1/p' "$out/pil-host-$c-delayed.txt")" "$sim" 1 | sed 's/ (limit.*//'
    fi
  fi
done

if ((ok_sketch && ok_host)); then
  echo "-- kill test: SIGKILL of dcservo rt mid-run"
  if check "rt killed mid-run through the simulated Arduino" through_arduino kill scenarios/boards/pid-ramp-kill.toml 1.5; then
    check "PWM at 0 V within the watchdog after the last (nonzero) command (50 ms + 1.024 ms tick + 0.4 ms parsing, simulated)" \
      test "$(json "$out/avr-kill.harness.json" "int(j['zero_volt_at_end'] and j['last_command_mv'] != 0 and 50 <= j['zero_volt_after_last_command_ms'] <= 51.5)")" = 1
    json "$out/avr-kill.harness.json" "'    host gone at %.3f s simulated, last V %d mV, 0 V %.3f ms after it' % (j['host_closed_at_s'], j['last_command_mv'], j['zero_volt_after_last_command_ms'])"
  fi
fi

duration=$(($(date +%s) - start))
"$py" - "$out" "$duration" <<'EOF'
import json, os, re, sys
out, duration = sys.argv[1], int(sys.argv[2])
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return None
def sim_rms(c):
    try:
        return float(open(f"{out}/sim-{c}.measured_rms_error_deg").read())
    except Exception:
        return None
summary = {"duration_s": duration, "paths": {"arduino-simavr": {}, "pil-qemu": {}}}
for c in ("pid", "smc"):
    sim = sim_rms(c)
    rt = load(f"{out}/avr-{c}/summary.json")
    h = load(f"{out}/avr-{c}.harness.json")
    if rt:
        summary["paths"]["arduino-simavr"][c] = {
            "controller": rt["controller"]["name"], "rms_error_deg": rt["figures"]["rms_error_deg"],
            "simulation_rms_error_deg": sim, "simulation_without_delay_rms_error_deg": sim_rms(f"{c}-no-delay"),
            "command_delay_mean_ms": h and h["command_delay_mean_ms"], "scenario_delay_ms": h and h["scenario_delay_ms"],
            "samples": rt["timing"]["samples"],
            "encoder_mismatches": h and h["encoder_mismatches"], "top_speed_rad_per_s": h and h["top_speed_rad_per_s"],
            "simulated_s": h and h["simulated_s"], "wall_s": h and h["wall_s"]}
    try:
        text = open(f"{out}/pil-{c}.txt").read()
        m = re.search(r"^pil (\S+) samples=(\d+) rms_error_deg=(\S+) max_abs_error_deg=(\S+) instructions_per_step=(\S+) instructions_per_step_max=(\S+)", text, re.M)
    except OSError:
        m = None
    if m:
        summary["paths"]["pil-qemu"][c] = {
            "controller": m.group(1), "rms_error_deg": float(m.group(3)), "simulation_rms_error_deg": sim_rms(f"{c}-no-delay"),
            "samples": int(m.group(2)), "instructions_per_step": float(m.group(5)),
            "instructions_per_step_max": float(m.group(6))}
summary["criteria"] = {}
for line in open(f"{out}/criteria.txt"):
    name, _, met = line.strip().partition("|")
    summary["criteria"][name] = met == "met"
k = load(f"{out}/avr-kill.harness.json")
if k:
    summary["kill"] = {"zero_volt_after_last_command_ms": k["zero_volt_after_last_command_ms"], "zero_volt_at_end": k["zero_volt_at_end"]}
json.dump(summary, open(f"{out}/summary.json", "w"), indent=2)
print(json.dumps(summary, indent=2))
EOF
echo "$passed $failed" >> "${DCSERVO_TEST_TALLY:-/dev/null}"
echo "boards: $passed passed, $failed failed (${duration} s); accuracy criteria: $(grep -c '|met' "$criteria") met, $(grep -c '|not met' "$criteria") not met"
((failed == 0))
