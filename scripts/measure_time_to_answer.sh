#!/usr/bin/env bash
# The time to an answer as ratios to a baseline commit (57ec6e0, the engine before the SIMD lanes),
# built and run beside this tree on the same machine in the same run: the whole step at 64k and
# 256k blocks on 1 and 2 threads (lump-point updates/s), one Table 1 critical depth (theta 65) on
# 2 threads (time and Ds), the examples of scripts/run_main.sh (table1 + fig13), and the 1 -> 2
# thread speedup of the theta 65 slope. Medians of REPEATS runs (examples: EXAMPLE_REPEATS), base
# and new alternating so that a drift of the machine hits both alike. About 11 minutes on 2
# idle cores (the baseline's examples are most of it); run it on an otherwise idle machine.
#   bash scripts/measure_time_to_answer.sh [--base DIR] [--repeats N] [--example-repeats N]
#                                          [--skip-build] [--no-examples] [--quick] [--out DIR]
# --quick passes --quick to the examples (a smoke test of this script, not figures to record);
# --summary-only reprints the table from DIR/runs.csv of an earlier run.
# The new tree also runs Table 1 theta 65 and the run_main examples with --damping adaptive (the
# knob: a second block of rows, each against the baseline's default).
# DIR (default build/time-to-answer-base) is a worktree of the baseline;
# it is created with `git worktree add --detach` when missing. Both trees are built with their
# release preset (targets bench_contacts, table1, fig13 only).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
new_tree=$(pwd)
base_commit=57ec6e0
base_tree="$new_tree/build/time-to-answer-base"
repeats=3
example_repeats=1
build=1
examples=1
quick=()
summary_only=0
out="$new_tree/results/time_to_answer"
while [ $# -gt 0 ]; do
  case "$1" in
  --base) base_tree=$2; shift 2 ;;
  --repeats) repeats=$2; shift 2 ;;
  --example-repeats) example_repeats=$2; shift 2 ;;
  --skip-build) build=0; shift ;;
  --no-examples) examples=0; shift ;;
  --quick) quick=(--quick); shift ;;
  --summary-only) summary_only=1; shift ;;
  --out) out=$2; shift 2 ;;
  *) echo "measure_time_to_answer.sh: unknown option '$1' (see the header of this script)" >&2
     exit 2 ;;
  esac
done
for n in "$repeats" "$example_repeats"; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "measure_time_to_answer.sh: repeats '$n' must be a positive integer" >&2; exit 2; }
done
mkdir -p "$out"
log="$out/runs.csv"
median() { sort -g | awk '$1 != "" {a[++n]=$1} END {if (n) print (n%2 ? a[(n+1)/2] : (a[n/2]+a[n/2+1])/2)}'; }
loadavg() { cut -d' ' -f1 /proc/loadavg; }
if [ "$summary_only" = 0 ]; then

if [ ! -d "$base_tree" ]; then
  git worktree add --detach "$base_tree" "$base_commit"
fi
got=$(git -C "$base_tree" rev-parse --short=7 HEAD)
[ "$got" = "$base_commit" ] || echo "warning: $base_tree is at $got, not $base_commit" >&2

targets=(bench_contacts table1 fig13)
if [ "$build" = 1 ]; then
  for tree in "$base_tree" "$new_tree"; do
    echo "== building ${targets[*]} in $tree" >&2
    if [ ! -f "$tree/build/release/CMakeCache.txt" ]; then
      (cd "$tree" && cmake --preset release >/dev/null)
    fi
    cmake --build "$tree/build/release" -j2 --target "${targets[@]}" >/dev/null
  done
fi

echo "tree,what,repeat,value,unit,load1" >"$log"
record() { echo "$1,$2,$3,$4,$5,$(loadavg)" >>"$log"; }

# Whole step, 3D double: Google Benchmark's lump_points_per_second of one repetition.
bench_rate() { # tree filter -> M lump-point updates/s
  "$1/build/release/bench/bench_contacts" --benchmark_filter="$2" --benchmark_min_time=0.5 \
    --benchmark_format=json 2>/dev/null |
    python3 -c 'import json,sys; b=json.load(sys.stdin)["benchmarks"]; print(b[0]["lump_points_per_second"]/1e6)'
}
# One example run: wall seconds (and the CSV it wrote in $3).
timed() { # dir args...
  local t0 t1
  t0=$(date +%s.%N)
  "$@" >/dev/null
  t1=$(date +%s.%N)
  python3 -c "print($t1 - $t0)"
}

echo "== step benchmarks ($repeats repeats)" >&2
for r in $(seq "$repeats"); do
  for size in 64k 256k; do
    for th in 1 2; do
      for tree in base new; do
        dir=$base_tree; [ $tree = new ] && dir=$new_tree
        record $tree "step_${size}_${th}t" "$r" "$(bench_rate "$dir" "^step/3d/double/$size/threads:$th/")" M_lump_per_s
      done
    done
  done
done

echo "== Table 1 theta 65 on 1 and 2 threads ($repeats repeats)" >&2
for r in $(seq "$repeats"); do
  for th in 2 1; do
    for tree in base new; do
      dir=$base_tree; [ $tree = new ] && dir=$new_tree
      res="$out/$tree-theta65-$th"
      record $tree "theta65_${th}t" "$r" "$(timed "$dir/build/release/examples/table1" --theta 65 --threads $th --out "$res")" s
      record $tree "theta65_${th}t_ds" "$r" "$(awk -F, 'NR==2 {print $2}' "$res/table1.csv")" m
    done
    # The knob: this tree with adaptive damping (the baseline has no such option).
    res="$out/new-theta65-$th-adaptive"
    record new "theta65_${th}t_adaptive" "$r" "$(timed "$new_tree/build/release/examples/table1" --theta 65 --threads $th --damping adaptive --out "$res")" s
    record new "theta65_${th}t_adaptive_ds" "$r" "$(awk -F, 'NR==2 {print $2}' "$res/table1.csv")" m
  done
done

if [ "$examples" = 1 ]; then
  echo "== scripts/run_main.sh's examples: table1, fig13 ($example_repeats repeats)" >&2
  for r in $(seq "$example_repeats"); do
    for tree in base new; do
      dir=$base_tree; [ $tree = new ] && dir=$new_tree
      total=0
      for ex in table1 fig13; do
        t=$(timed "$dir/build/release/examples/$ex" ${quick[@]+"${quick[@]}"} --out "$out/$tree-$ex")
        record $tree "$ex" "$r" "$t" s
        total=$(python3 -c "print($total + $t)")
      done
      record $tree run_main_examples "$r" "$total" s
    done
    total=0
    for ex in table1 fig13; do
      t=$(timed "$new_tree/build/release/examples/$ex" ${quick[@]+"${quick[@]}"} --damping adaptive --out "$out/new-$ex-adaptive")
      record new "${ex}_adaptive" "$r" "$t" s
      total=$(python3 -c "print($total + $t)")
    done
    record new run_main_examples_adaptive "$r" "$total" s
  done
  for ex in table1 fig13; do
    if ! diff -q "$out/base-$ex/$ex.csv" "$out/new-$ex/$ex.csv" >/dev/null; then
      echo "note: $ex.csv differs between base and new (Ds moved?):" >&2
      diff "$out/base-$ex/$ex.csv" "$out/new-$ex/$ex.csv" >&2 || true
    fi
  done
fi

fi # summary_only

# The table: medians per (tree, what), then new / base.
med() { awk -F, -v t="$1" -v w="$2" '$1==t && $2==w {print $4}' "$log" | median; }
{
  echo
  echo "time to answer: this tree ($(git rev-parse --short HEAD)$(git diff --quiet || echo '+changes')) against $base_commit;"
  echo "medians of up to $(awk -F, 'NR>1 && $2 ~ /^(step|theta)/ {if ($3>m) m=$3} END {print m+0}' "$log") repeats (examples $(awk -F, 'NR>1 && $2=="table1" {if ($3>m) m=$3} END {print m+0}' "$log")${quick[0]:+, examples with --quick}); load average during the runs: $(awk -F, 'NR>1 {print $6}' "$log" | sort -g | sed -n '1p;$p' | paste -sd- -)"
  printf '%-34s %12s %12s %9s %s\n' figure base new new/base better
  row() { # what label unit better(higher|lower) [the new tree's what, default the same]
    local b n
    b=$(med base "$1"); n=$(med new "${5:-$1}")
    [ -n "$b" ] && [ -n "$n" ] || return 0
    printf '%-34s %12.4g %12.4g %9.3f %s\n' "$2 [$3]" "$b" "$n" "$(python3 -c "print($n / $b)")" "$4"
  }
  row step_64k_1t "step 3D 64k, 1 thread" "M lump/s" higher
  row step_64k_2t "step 3D 64k, 2 threads" "M lump/s" higher
  row step_256k_1t "step 3D 256k, 1 thread" "M lump/s" higher
  row step_256k_2t "step 3D 256k, 2 threads" "M lump/s" higher
  row theta65_2t "Table 1 theta 65, 2 threads" s lower
  row theta65_2t_ds "  its Ds" m same
  row theta65_1t "Table 1 theta 65, 1 thread" s lower
  row table1 "table1 (run_main)" s lower
  row fig13 "fig13 (run_main)" s lower
  row run_main_examples "run_main.sh examples" s lower
  echo "with the knob --damping adaptive in this tree (the baseline's default beside it):"
  row theta65_2t "Table 1 theta 65, 2 threads" s lower theta65_2t_adaptive
  row theta65_2t_ds "  its Ds" m same theta65_2t_adaptive_ds
  row theta65_1t "Table 1 theta 65, 1 thread" s lower theta65_1t_adaptive
  row table1 "table1 (run_main)" s lower table1_adaptive
  row fig13 "fig13 (run_main)" s lower fig13_adaptive
  row run_main_examples "run_main.sh examples" s lower run_main_examples_adaptive
  for tree in base new; do
    s1=$(med $tree theta65_1t); s2=$(med $tree theta65_2t)
    [ -n "$s1" ] && [ -n "$s2" ] || continue
    printf '%-34s %s\n' "speedup 1->2 threads theta 65, $tree" "$(python3 -c "print(round($s1 / $s2, 3))")"
  done
  echo "every run: $log"
} | tee "$out/summary.txt"
