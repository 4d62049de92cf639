#!/usr/bin/env bash
# Load test: builds bench/load_soak (release preset) and runs it at the lowest priority (nice 19:
# a 10-minute run must not hold the CPU lock on a shared machine, so its steps per second show the
# contention of the moment). Prints the memory per block and per contact, then the soak model's
# blocks, contacts, memory and steps per second, and its resident memory every --sample seconds
# (it must stay flat: no step allocates). Rows go to results/load/soak.csv.
#   bash scripts/load_soak.sh [--blocks N (default 1e6)] [--minutes M (default 10)] [--sample S]
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install_deps.sh
cmake --preset release >/dev/null
nice -n 10 cmake --build --preset release -j2 --target load_soak
nice -n 19 build/release/bench/load_soak "$@"
