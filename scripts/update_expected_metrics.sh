#!/usr/bin/env bash
# Regenerates data/expected/<scenario>.metrics.json, the regression baseline that
# tests/scenario/test_shipped_scenarios.cpp compares every shipped scenario against. Run it only when a
# change is meant to alter planning results, and say why in the commit.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --build build -j"$(nproc)" --target riskplan_cli
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for scenario in data/scenarios/*.yaml; do
  name=$(basename "$scenario" .yaml)
  # Exit status 1 (mission failed) still writes metrics; the test reports the failure.
  build/apps/riskplan replay "$scenario" --out "$tmp/$name" --quiet --no-plots || [ $? -eq 1 ]
  cp "$tmp/$name/metrics.json" "data/expected/$name.metrics.json"
  echo "updated data/expected/$name.metrics.json"
done
