#!/usr/bin/env bash
# The main job (run by `make demo` after set-up): the node stack walks the paper's changing-slope
# scenario and records it to a bag; the bag is analysed (tables, figures, report); then every
# paper scenario runs in the in-process loop for a summary table.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/env.sh
OUT=out/demo
rm -rf "$OUT"
mkdir -p "$OUT"
echo "== 1/3 the node stack on config/scenarios/paper_2_changing_slope.yaml (lockstep) =="
walker_stack --scenario config/scenarios/paper_2_changing_slope.yaml --bag "$OUT/bag"
echo
echo "== 2/3 analysis of the bag (tables, figures, report; the animation on request) =="
walker_analyze "$OUT/bag" --out "$OUT/analysis" --no-gif
echo "demo: the animation of the walk: walker_analyze $OUT/bag --out $OUT/analysis_gif"
echo
echo "== 3/3 every paper scenario in process (same core, no ROS) =="
python scripts/demo.py
echo
echo "demo: bag $OUT/bag, report $OUT/analysis/report.md, figures $OUT/analysis/*.png"
