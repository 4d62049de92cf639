#!/usr/bin/env bash
# Builds fdem and runs the whole test suite (ctest), installing missing packages first.
#   bash scripts/run_tests.sh            # preset "ci": the tests and examples under ASan+UBSan,
#                                        # warnings as errors (what CI runs)
#   bash scripts/run_tests.sh --release  # preset "release" (-O3) instead: a faster build
#   bash scripts/run_tests.sh --asan   # additionally build and test the debug-asan preset
# Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

asan=0
release=0
for arg in "$@"; do
  case "$arg" in
    --asan) asan=1 ;;
    --release) release=1 ;;
    *)
      echo "run_tests.sh: unknown argument '$arg'" >&2
      exit 2
      ;;
  esac
done

bash scripts/install_deps.sh

if [[ $release -eq 1 ]]; then
  presets=(release)
else
  presets=(ci)
fi
if [[ $asan -eq 1 ]]; then
  presets+=(debug-asan)
fi

for preset in "${presets[@]}"; do
  echo "==== preset ${preset}: configure"
  cmake --preset "${preset}"
  echo "==== preset ${preset}: build"
  cmake --build --preset "${preset}" -j2
  echo "==== preset ${preset}: test"
  ctest --preset "${preset}" --output-on-failure -j2
done
