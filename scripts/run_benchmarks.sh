#!/usr/bin/env bash
# Builds fdem's release benchmarks and runs them, writing results/bench/<name>.json (5 repetitions,
# aggregates only) and printing a table of medians (needs python3; skipped without it).
#   bash scripts/run_benchmarks.sh                  # all benchmarks, default flags (-O3)
#   bash scripts/run_benchmarks.sh --native         # -march=native (FDEM_NATIVE=ON), own build dir
#   bash scripts/run_benchmarks.sh --filter 'step/3d/double/64k'   # a benchmark regex
#   bash scripts/run_benchmarks.sh --only bench_triad --repetitions 3
# Environment: BUILD_DIR (default build/bench or build/bench-native), OUT_DIR (results/bench).
# Timings are wall-clock: run on a quiet machine (the script prints the load average first).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

native=0
filter=""
only=""
reps=5
while [[ $# -gt 0 ]]; do
  case "$1" in
    --native) native=1 ;;
    --filter)
      filter="$2"
      shift
      ;;
    --only)
      only="$2"
      shift
      ;;
    --repetitions)
      reps="$2"
      shift
      ;;
    -h | --help)
      sed -n '2,9p' "$0"
      exit 0
      ;;
    *)
      echo "run_benchmarks.sh: unknown argument '$1'" >&2
      exit 2
      ;;
  esac
  shift
done

bash scripts/install_deps.sh # cmake, ninja, Eigen, Google Benchmark, gnuplot (apt-get)

benches=(bench_triad bench_setup bench_contacts bench_effects)
if [[ -n "$only" ]]; then
  benches=("$only")
fi
suffix=""
if [[ $native -eq 1 ]]; then
  suffix="-native"
fi
build="${BUILD_DIR:-build/bench${suffix}}"
out="${OUT_DIR:-results/bench}"
mkdir -p "$out"

echo "==== configure ${build} (Release, FDEM_NATIVE=$([[ $native -eq 1 ]] && echo ON || echo OFF))"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DFDEM_BUILD_TESTS=OFF \
  -DFDEM_BUILD_EXAMPLES=OFF -DFDEM_BUILD_BENCHMARKS=ON \
  -DFDEM_NATIVE="$([[ $native -eq 1 ]] && echo ON || echo OFF)" >/dev/null
echo "==== build ${benches[*]}"
cmake --build "$build" -j2 --target "${benches[@]}"

echo "==== machine: $(nproc) CPUs, load average:$(uptime | sed 's/.*load average://')"
for b in "${benches[@]}"; do
  json="${out}/${b}${suffix}.json"
  echo "==== ${b} -> ${json}"
  args=(--benchmark_out="$json" --benchmark_out_format=json
    --benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true)
  if [[ -n "$filter" ]]; then
    args+=(--benchmark_filter="$filter")
  fi
  "${build}/bench/${b}" "${args[@]}"
done

if ! command -v python3 >/dev/null 2>&1; then
  echo "==== python3 not found: no table of medians (the JSON files hold them)"
  exit 0
fi
echo "==== medians of ${reps} repetitions"
python3 - "$out" "$suffix" "${benches[@]}" <<'EOF'
import json, sys
out, suffix, names = sys.argv[1], sys.argv[2], sys.argv[3:]
cols = [("us_per_step", "us/step", 1.0), ("lump_points_per_second", "Mlump/s", 1e-6),
        ("ns_per_contact", "ns/contact", 1.0), ("bytes_per_lump_point", "B/lump", 1.0),
        ("bandwidth_fraction", "of triad", 1.0), ("blocks_per_second", "Mblocks/s", 1e-6),
        ("bytes_per_second", "GB/s", 1e-9)]
for name in names:
    try:
        data = json.load(open(f"{out}/{name}{suffix}.json"))
    except OSError:
        continue
    rows = [b for b in data["benchmarks"] if b.get("aggregate_name") == "median"]
    if not rows:
        continue
    used = [c for c in cols if any(c[0] in r for r in rows)]
    width = max(len(r["run_name"]) for r in rows)
    print(f"\n{name}{suffix}")
    print(f"{'benchmark':<{width}}  {'time':>12}" + "".join(f"  {c[1]:>10}" for c in used))
    for r in rows:
        t = f"{r['real_time']:.4g} {r['time_unit']}"
        vals = "".join(f"  {r[c[0]] * c[2]:>10.4g}" if c[0] in r else f"  {'':>10}" for c in used)
        print(f"{r['run_name']:<{width}}  {t:>12}{vals}")
EOF
