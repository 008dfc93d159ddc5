#!/usr/bin/env bash
# Set-up, build and the main job: the README's first quick-start command. For now the main job
# reproduces the paper's Fig. 1 (embedded default config) and Fig. 2 with pev-sim.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
build/bin/pev-sim --out out/paper_fig1
build/bin/pev-sim --config config/paper_fig2.yaml --out out/paper_fig2
echo "results: out/paper_fig1 and out/paper_fig2 (summary.json, trajectory.csv, problem.json, *.png)"
