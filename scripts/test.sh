#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: install what is missing, build (with
# warnings fatal when CI=true), run every CTest test. Extra CTest arguments can be given in
# UMV_CTEST_ARGS, e.g. UMV_CTEST_ARGS="-LE slow" to skip the slow tests locally.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
werror=OFF
if [[ "${CI:-}" == "true" ]]; then werror=ON; fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DUMV_WARNINGS_AS_ERRORS="$werror"
cmake --build build -j2
# shellcheck disable=SC2086
ctest --test-dir build --output-on-failure -j2 ${UMV_CTEST_ARGS:-}
