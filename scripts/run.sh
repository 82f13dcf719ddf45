#!/usr/bin/env bash
# The main job on defaults: install what is missing, build, train the default stunt
# (MiniHop) on a short budget, evaluate it and the shipped fully trained MiniHop policy the
# same way (3 stunts per episode, domain randomization on, seeds not used in training, plus
# the 50 s driving test), and write the report: runs/minihop-DATE/report.txt with the JSON
# files beside it, and the comparison with the shipped WASABI-style baselines (same seeds):
# runs/minihop-DATE/comparison/report.html (.json, .csv).
#   UMV_TRAIN_ITERATIONS  training iterations (default: configs/train.yaml's 3000, 18.4M env
#                         steps; the shipped policy's command)
#   UMV_EVAL_EPISODES     evaluation episodes per policy (default 50, 150 stunts)
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2

umv=build/cli/umv
run="runs/minihop-$(date +%Y%m%d-%H%M%S)"
episodes="${UMV_EVAL_EPISODES:-50}"
"$umv" train --stunt stunts/minihop.yaml --out "$run" ${UMV_TRAIN_ITERATIONS:+--iterations "$UMV_TRAIN_ITERATIONS"}

report="$run/report.txt"
{
  echo "# MiniHop: this run ($run) and the shipped policy (policies/minihop), same seeds"
  echo
  for policy in "$run/policy.bin" policies/minihop/policy.bin; do
    name=$([ "$policy" = "$run/policy.bin" ] && echo this_run || echo shipped)
    "$umv" eval --policy "$policy" --episodes "$episodes" --json "$run/eval_$name.json"
    "$umv" eval --policy "$policy" --driving --episodes 10 --json "$run/driving_$name.json"
    echo
  done
  "$umv" report --stunt stunts/minihop.yaml --episodes "$episodes" --out "$run/comparison" \
    --policies "$run/policy.bin" policies/minihop/policy.bin policies/baselines/wasabi_minihop_*/policy.bin
} | tee "$report.tmp"
mv "$report.tmp" "$report"
echo "report: $report and $run/comparison/report.html"
