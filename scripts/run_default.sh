#!/usr/bin/env bash
# Installs the dependencies, builds riskplan (Release) in build/, and replays the shipped
# default scenario — the paper's experiment 2 (car, central obstacle, risk-aware iGPMP2) —
# writing its metrics, CSVs, figures and animation to out/default/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target riskplan_cli
# --force only replaces riskplan's own outputs in out/default; nothing else there is touched.
build/apps/riskplan replay data/scenarios/experiment2_car.yaml --out out/default --force
echo
echo "figures:   out/default/figures/ (initial.png, step_*.png, final.png, summary.png)"
echo "animation: out/default/animation.gif"
echo "metrics:   out/default/metrics.json"
