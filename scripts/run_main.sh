#!/usr/bin/env bash
# Builds the release preset and runs fdem's main job, installing missing packages first.
# For now the main job is a placeholder (build/release/examples/main_job); the paper reproduction
# (table1, fig13) replaces it and will print where its results are.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install_deps.sh
cmake --preset release
cmake --build --preset release -j2
./build/release/examples/main_job
