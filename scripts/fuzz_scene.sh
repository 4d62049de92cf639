#!/usr/bin/env bash
# libFuzzer on the scene-file reader (fdem/io/scene_file.hpp): builds tests/fuzz/fuzz_scene_file.cpp
# with clang 14 and -fsanitize=fuzzer,address,undefined into build/fuzz/, seeds the corpus with the
# shipped scenes (examples/scenes/*.toml), tests/fuzz/corpus/*.toml and the inputs that once
# crashed it (tests/fuzz/regressions/*.toml, each with its test in tests/test_fuzz_regressions.cpp),
# gives it a dictionary of the reader's keys, and fuzzes for a fixed time. A crash, sanitizer
# report, leak, uncaught exception or hang (> 10 s on one input) stops it with the input saved
# under build/fuzz/artifacts/.
#   bash scripts/fuzz_scene.sh [--seconds N (default 300)]
# Exits non-zero when libFuzzer found a defect. Prints the executions and the time.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

seconds=300
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds)
      seconds="$2"
      shift
      ;;
    -h | --help)
      sed -n '2,10p' "$0"
      exit 0
      ;;
    *)
      echo "fuzz_scene.sh: unknown argument '$1'" >&2
      exit 2
      ;;
  esac
  shift
done
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [[ "$seconds" -eq 0 ]]; then
  echo "fuzz_scene.sh: --seconds '$seconds' is not a positive whole number" >&2
  exit 2
fi

bash scripts/install_deps.sh --fuzz
out=build/fuzz
mkdir -p "$out/corpus" "$out/artifacts"
# Rebuilt when the target or any library header is newer than the program.
if [[ ! -x "$out/fuzz_scene_file" || -n "$(find include tests/fuzz -newer "$out/fuzz_scene_file" \
  -name '*.?pp' | head -1)" ]]; then
  echo "==== build $out/fuzz_scene_file"
  # shellcheck disable=SC2046
  nice -n 10 clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined \
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer -Iinclude $(pkg-config --cflags eigen3) \
    tests/fuzz/fuzz_scene_file.cpp -o "$out/fuzz_scene_file"
fi

# The dictionary: every key and choice the reader knows, as quoted strings.
grep -oh '"[a-z_0-9]*"' include/fdem/io/scene_file.hpp include/fdem/io/toml_reader.hpp |
  sort -u | grep -v '^""$' >"$out/scene.dict"
printf '%s\n' '"="' '"[["' '"]]"' '"["' '"]"' '"\x0A"' '"true"' '"false"' '"1e308"' '"-0"' \
  '"nan"' '"inf"' >>"$out/scene.dict"
shopt -s nullglob
seeds=(examples/scenes/*.toml tests/fuzz/corpus/*.toml tests/fuzz/regressions/*.toml)
cp "${seeds[@]}" "$out/corpus/"
echo "==== fuzz for ${seconds} s from ${#seeds[@]} seed scenes (${seeds[*]})"
start=$(date +%s)
rc=0
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$out/fuzz_scene_file" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=16384 \
  -dict="$out/scene.dict" -artifact_prefix="$out/artifacts/" -print_final_stats=1 "$out/corpus" \
  2>"$out/fuzz.log" || rc=$?
grep -E "stat::number_of_executed_units|stat::peak_rss_mb|Done [0-9]+ runs" "$out/fuzz.log" || true
echo "==== fuzz_scene.sh: $(($(date +%s) - start)) s, corpus $(ls "$out/corpus" | wc -l) inputs, exit ${rc}"
if [[ $rc -ne 0 ]]; then
  tail -40 "$out/fuzz.log" >&2
  echo "fuzz_scene.sh: libFuzzer found a defect; the input is in $out/artifacts/" >&2
fi
exit "$rc"
