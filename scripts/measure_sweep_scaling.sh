#!/usr/bin/env bash
# Wall time of one sweep run three ways, each from scratch: serial (1 rank x 1 thread), 1 rank x 2
# threads (points across the threads), 2 MPI ranks x 1 thread; checks that the three result files
# are byte for byte the same. Each run holds the CPU lock (/tmp/fdem_cpu.lock) for itself only.
#   bash scripts/measure_sweep_scaling.sh [BUILD_DIR] [REPEATS] -- EXAMPLE ARGS...
#   bash scripts/measure_sweep_scaling.sh build/release 3 -- probability --quick --realisations 8
# Prints one line per run and the median of each configuration (docs/SCALING.md).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${1:-build/release}
repeats=${2:-3}
shift 2 || true
[[ "${1:-}" == "--" ]] && shift
(($# > 0)) || set -- probability --quick --realisations 8
example=$1
shift
bin="$build/examples/$example"
[[ -x "$bin" ]] || { echo "measure_sweep_scaling.sh: $bin not built" >&2; exit 2; }
out=$(mktemp -d /tmp/fdem_scaling.XXXXXX)
mpi=(mpirun --oversubscribe --allow-run-as-root --bind-to none
  --mca btl_vader_single_copy_mechanism none -np 2)
declare -A times cpus
run() { # name, command...
  local name=$1
  shift
  rm -rf "$out/$name"
  # Wall, user and system seconds of the run and its children (the ranks are mpirun's), timed
  # inside the lock (the wait for it is not the run's).
  local t
  t=$(flock /tmp/fdem_cpu.lock bash -c 'TIMEFORMAT="%R %U %S"; { time "$@" > "$0" 2>&1; } 2>&1' \
    "$out/$name.log" "$@" --out "$out/$name" --fresh)
  read -r wall user sys <<< "$t"
  times[$name]+="$wall "
  cpus[$name]+="$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }') "
  printf '%-9s wall %8.2f s  cpu %8.2f s  (load %s)\n' "$name" "$wall" "$(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }')" "$(cut -d' ' -f1 /proc/loadavg)"
}
for ((i = 0; i < repeats; ++i)); do
  run serial "$bin" "$@" --threads 1 --parallel across
  run threads2 "$bin" "$@" --threads 2 --parallel across
  run ranks2 "${mpi[@]}" "$bin" "$@" --threads 1
done
csv="${example}_points.csv"
for name in threads2 ranks2; do
  if cmp -s "$out/serial/$csv" "$out/$name/$csv"; then
    echo "$name: $csv identical to serial ($(wc -l < "$out/serial/$csv") lines)"
  else
    echo "$name: $csv DIFFERS from serial" >&2
    exit 1
  fi
done
median() { tr ' ' '\n' | grep . | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
for name in serial threads2 ranks2; do
  echo "median $name: wall $(echo "${times[$name]}" | median) s, cpu $(echo "${cpus[$name]}" | median) s over $repeats run(s)"
done
rm -rf "$out"
