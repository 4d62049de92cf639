#!/usr/bin/env bash
# Builds and runs the whole test suite under the sanitizers, installing missing packages first.
#   bash scripts/run_sanitizers.sh           # both: AddressSanitizer+UBSan, then ThreadSanitizer
#   bash scripts/run_sanitizers.sh --asan    # only the debug-asan preset (g++, Debug, ASan+UBSan)
#   bash scripts/run_sanitizers.sh --tsan    # only the tsan preset (clang 14, libomp + Archer)
# Each preset builds into build/<preset>; the time each took is printed at the end.
# Exits non-zero if any preset fails (all selected presets still run).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

want_asan=0
want_tsan=0
for arg in "$@"; do
  case "$arg" in
    --asan) want_asan=1 ;;
    --tsan) want_tsan=1 ;;
    -h | --help)
      sed -n '2,7p' "$0"
      exit 0
      ;;
    *)
      echo "run_sanitizers.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done
if [[ $want_asan -eq 0 && $want_tsan -eq 0 ]]; then
  want_asan=1
  want_tsan=1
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

failed=()
summary=()
for preset in "${presets[@]}"; do
  start=$(date +%s)
  status=ok
  echo "==== preset ${preset}: configure"
  if ! cmake --preset "${preset}"; then
    status="configure failed"
  else
    echo "==== preset ${preset}: build"
    if ! cmake --build --preset "${preset}" -j2; then
      status="build failed"
    else
      echo "==== preset ${preset}: test"
      if ! ctest --preset "${preset}" --output-on-failure -j2; then
        status="tests failed"
      fi
    fi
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
  echo "run_sanitizers.sh: failed: ${failed[*]}" >&2
  exit 1
fi
