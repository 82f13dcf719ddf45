#!/usr/bin/env bash
# The main job on defaults. At this stage of the project: install what is missing, build,
# and run the UMV simulation demo (balance from a lean while rolling, then an open-loop hop),
# writing the trajectory to runs/demo/trajectory.csv. Later stages train, evaluate, report.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
mkdir -p runs/demo
build/cli/umv sim --csv runs/demo/trajectory.csv "$@"
