#!/usr/bin/env bash
# Set-up, build and the main job: the README's first quick-start command. The main job runs one
# horizon of the default fleet (config/fleet.yaml) as separate processes on LCM, with a log, a
# plan plot and the gap to pev-benchmark's optimum; then the paper's Fig. 1 and Fig. 2 in pev-sim.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
rm -rf out/horizon
tools/run_horizon.sh --out out/horizon
build/bin/pev-sim --out out/paper_fig1
build/bin/pev-sim --config config/paper_fig2.yaml --out out/paper_fig2
echo "fleet horizon: out/horizon/summary.json, its LCM log out/horizon/horizon_*.lcmlog, plot out/horizon/plan.png"
echo "paper: out/paper_fig1 and out/paper_fig2 (summary.json, trajectory.csv, problem.json, *.png)"
