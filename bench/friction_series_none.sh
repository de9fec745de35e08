#!/bin/bash
# The identified friction plant's PID sine run through the CLI (`dcservo run --series none`,
# 1000 s) against the same plant with τ_c = 0, alternately, back to back (docs/performance.md,
# "Coulomb friction"). Usage: bench/friction_series_none.sh [CLI = build/dcservo] [pairs = 5]
set -euo pipefail
cli=${1:-build/dcservo}
pairs=${2:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
write() {  # $1 file, $2 coulomb_friction_nm
  cat > "$1" <<TOML
name = "identified friction plant, PID sine"
duration_s = 1000.0
[plant]
preset = "qube-servo-2"
attachment = "none"
resistance_ohm = 8.4
inductance_h = 0.00116
torque_constant_nm_per_a = 0.042
backemf_constant_v_s_per_rad = 0.042
rotor_inertia_kgm2 = 4.62e-06
hub_mass_kg = 0.0
viscous_friction_nm_s_per_rad = 0.0
coulomb_friction_nm = $2
load_torque_nm = 0.0
voltage_limit_v = 5.0
[reference]
type = "sine"
[[controller]]
type = "pid"
TOML
}
write "$dir/friction.toml" 2.0e-4
write "$dir/linear.toml" 0.0
run() {  # prints the child's CPU seconds (user + sys, from getrusage) and wall seconds
  /usr/bin/python3 - "$cli" "$1" "$dir/out" <<'PY'
import resource, subprocess, sys, time
before = resource.getrusage(resource.RUSAGE_CHILDREN)
t0 = time.perf_counter()
subprocess.run([sys.argv[1], "run", sys.argv[2], "--series", "none", "--out", sys.argv[3], "--quiet"], check=True)
wall = time.perf_counter() - t0
after = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
print(f"{cpu:.4f} {wall:.4f}")
PY
  rm -rf "$dir/out"
}
for ((k = 0; k < pairs; ++k)); do
  read -r cl wl <<< "$(run "$dir/linear.toml")"
  read -r cf wf <<< "$(run "$dir/friction.toml")"
  echo "pair $k: linear cpu $cl s wall $wl s, friction cpu $cf s wall $wf s, cpu ratio $(echo "scale=3; $cf / $cl" | bc)"
done
