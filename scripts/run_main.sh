#!/usr/bin/env bash
# Builds the release preset's table1 and fig13 examples and runs both with their default settings,
# installing missing packages first: Table 1 (three sets of joints, theta 60-75 deg) and Fig. 13
# (one set of joints, theta 50-80 deg) of the paper, each beside the LEM. Their CSVs, PNGs and
# gnuplot scripts go to results/table1/ and results/fig13/ (RESULTS_DIR=... to move them).
# A few minutes on 2 free cores; OpenMP with 2 threads slows down badly when the other core is
# busy, so on a shared machine OMP_NUM_THREADS=1 is often faster.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install_deps.sh
cmake --preset release
cmake --build --preset release -j2 --target table1 fig13

results="${RESULTS_DIR:-results}"
for name in table1 fig13; do
  echo "==== ${name}"
  ./build/release/examples/${name} --out "${results}/${name}"
done
echo
echo "Results:"
for name in table1 fig13; do
  echo "  ${results}/${name}/${name}.csv  ${results}/${name}/${name}.png"
done
