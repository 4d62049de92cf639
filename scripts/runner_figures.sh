#!/usr/bin/env bash
# The scene runner's figures (docs/SCENES.md), for a quiet machine:
#   - `fdem check` wall time on every shipped scene (target < 1 s each);
#   - `fdem critical-depth` on table1_theta65.toml: Ds and bracket (must equal
#     `table1 --theta 65`'s 47 m, which this script also runs unless SKIP_TABLE1=1);
#   - the benched 3D scene and the 3D wedge to a verdict on 2 threads: blocks, contacts,
#     stages, steps, Ds, wall and CPU time (target < 5 min each on 2 idle cores).
# Each figure line is printed with the load average beside it. Usage (from the repository root,
# after building fdem_runner and table1 in build/release):
#   bash scripts/runner_figures.sh [build/release] [results/runner_figures]
set -euo pipefail
build=${1:-build/release}
out=${2:-results/runner_figures}
fdem=$build/examples/fdem
mkdir -p "$out"
TIMEFORMAT='%R %U %S'
load() { cut -d' ' -f1-3 /proc/loadavg; }
timed() { # timed LOG CMD... -> "wall user sys" of CMD, its output in LOG
  local log=$1; shift
  { time "$@" >"$log" 2>&1; } 2>&1 | tail -1
}

echo "== fdem check (wall s; load avg)"
for scene in examples/scenes/*.toml; do
  case $scene in *tilt_case*) continue ;; esac # tilt files are for `fdem tilt`
  read -r wall user sys < <(timed "$out/check_$(basename "$scene" .toml).txt" "$fdem" check "$scene")
  echo "$(basename "$scene"): wall $wall s (cpu $(awk "BEGIN{print $user + $sys}") s); load $(load)"
done

search() { # search NAME THREADS
  local name=$1 threads=$2
  read -r wall user sys < <(timed "$out/$name.txt" "$fdem" critical-depth \
    "examples/scenes/$name.toml" --threads "$threads" --quiet --out "$out/$name")
  local json=$out/$name/critical_depth.json
  python3 - "$json" "$wall" "$user" "$sys" "$threads" "$(load)" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
r = j["result"]
wall, user, sys_, threads, load = sys.argv[2:]
print(f"{j['scene']}: {j['combination']}, {j['blocks']} blocks, {j['contacts']} contacts; "
      f"Ds {r['ds_m']} m bracket {r['bracket_m']}, {r['stages']} stages, {r['steps']} steps; "
      f"--threads {threads}: wall {wall} s, cpu {float(user) + float(sys_):.1f} s; load {load}")
PY
}

echo "== fdem critical-depth"
search table1_theta65 2
if [ "${SKIP_TABLE1:-0}" != 1 ]; then
  read -r wall user sys < <(timed "$out/table1_65.txt" "$build/examples/table1" --theta 65 \
    --threads 2 --out "$out/table1")
  echo "table1 --theta 65: $(grep -E '^ *65 ' "$out/table1_65.txt" | head -1) (wall $wall s)"
fi
search benched_four_sets 2
search wedge_3d 2
