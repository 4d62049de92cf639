#!/usr/bin/env bash
# Builds and runs the whole test suite under the sanitizers, installing missing packages first.
#   bash scripts/run_sanitizers.sh           # both: AddressSanitizer+UBSan, then ThreadSanitizer
#   bash scripts/run_sanitizers.sh --asan    # only the debug-asan preset (the ci preset's ASan+UBSan)
#   bash scripts/run_sanitizers.sh --tsan    # only the tsan preset (clang 14, libomp + Archer)
# Options: --lock FILE  take `flock FILE` around each chunk (a shared machine: no hold is longer
#                       than one chunk's build and tests), e.g. --lock /tmp/fdem_cpu.lock
#          --chunk N    test executables per chunk (default 3; 0 = all in one chunk); each chunk is
#                       built and then tested in one hold of the lock
#          --only REGEX build and run only the test executables whose name matches REGEX
# Each preset builds its test executables (benchmarks and examples are off in these presets)
# into build/<preset> and runs their tests, chunk by chunk, the downstream tests last; the time
# each preset took is printed at the end. Exits non-zero if any preset fails (all
# selected presets still run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

want_asan=0
want_tsan=0
lock=""
chunk=3
only=""
while [[ $# -gt 0 ]]; do
  case "$1" in
    --asan) want_asan=1 ;;
    --tsan) want_tsan=1 ;;
    --lock)
      lock="$2"
      shift
      ;;
    --chunk)
      chunk="$2"
      shift
      ;;
    --only)
      only="$2"
      shift
      ;;
    -h | --help)
      sed -n '2,14p' "$0"
      exit 0
      ;;
    *)
      echo "run_sanitizers.sh: unknown argument '$1'" >&2
      exit 2
      ;;
  esac
  shift
done
if [[ $want_asan -eq 0 && $want_tsan -eq 0 ]]; then
  want_asan=1
  want_tsan=1
fi
if ! [[ "$chunk" =~ ^[0-9]+$ ]]; then
  echo "run_sanitizers.sh: --chunk '$chunk' is not a count" >&2
  exit 2
fi

presets=()
if [[ $want_asan -eq 1 ]]; then
  presets+=(debug-asan)
fi
if [[ $want_tsan -eq 1 ]]; then
  presets+=(tsan)
  bash scripts/install_deps.sh --tsan
else
  bash scripts/install_deps.sh
fi

# Runs "$@" under the lock when one was given.
# Prints how long it waited for the lock and how long it held it.
locked() {
  if [[ -n "$lock" ]]; then
    flock "$lock" bash -c 't1=$(date +%s); echo "==== (lock: waited $((t1 - $0)) s)"; rc=0
      "$@" || rc=$?; echo "==== (lock: held $(($(date +%s) - t1)) s)"; exit $rc' "$(date +%s)" "$@"
  else
    "$@"
  fi
}

# The test executables, from tests/CMakeLists.txt's fdem_add_test(<name> ...) lines.
# (indented ones too: those inside an if(), such as the scene-file tests that need toml++).
mapfile -t executables < <(sed -n 's/^[[:space:]]*fdem_add_test(\([A-Za-z0-9_]*\) .*/\1/p' tests/CMakeLists.txt)
if [[ -n "$only" ]]; then
  mapfile -t executables < <(printf '%s\n' "${executables[@]}" | grep -E -- "$only" || true)
fi
if [[ ${#executables[@]} -eq 0 ]]; then
  echo "run_sanitizers.sh: no test executable selected" >&2
  exit 2
fi

failed=()
failed_tests=()
summary=()
for preset in "${presets[@]}"; do
  start=$(date +%s)
  status=ok
  echo "==== preset ${preset}: configure"
  if ! cmake --preset "${preset}" >/dev/null; then
    status="configure failed"
  else
    step=${chunk}
    [[ $step -eq 0 ]] && step=${#executables[@]}
    for ((i = 0; i < ${#executables[@]}; i += step)); do
      targets=("${executables[@]:i:step}")
      regex="^($(IFS='|'; echo "${targets[*]}"))\\."
      last=$((i + step >= ${#executables[@]}))
      if [[ $last -eq 1 && -z "$only" ]]; then
        regex="${regex}|^downstream_" # the downstream tests (install, add_subdirectory) last
      fi
      echo "==== preset ${preset}: build and test ${targets[*]}"
      # One hold of the lock per chunk: its build, then its tests.
      if ! locked bash -c 'cmake --build --preset "$0" -j2 --target "${@:2}" || exit 100
        t0=$(date +%s); ctest --preset "$0" --output-on-failure -R "$1"; rc=$?
        echo "==== ctest took $(($(date +%s) - t0)) s"; exit $rc' "${preset}" "${regex}" "${targets[@]}"; then
        status="failed (${targets[*]})"
        failed_tests+=("${preset}:${targets[*]}")
      fi
    done
  fi
  elapsed=$(($(date +%s) - start))
  summary+=("${preset}: ${status} in $((elapsed / 60)) min $((elapsed % 60)) s")
  if [[ "$status" != ok ]]; then
    failed+=("$preset")
  fi
done

echo "==== run_sanitizers.sh summary"
printf '  %s\n' "${summary[@]}"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "run_sanitizers.sh: failed: ${failed[*]} ${failed_tests[*]:-}" >&2
  exit 1
fi
