#!/usr/bin/env bash
# Runs bench_physics and prints the median cost per physics step of the UMV on ODE and on
# MuJoCo, their ratio, the reset costs and the 2-thread scaling of independent ODE worlds.
# Usage: benchmarks/physics_ratio.sh [extra benchmark flags]; BENCH overrides the binary.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bench="${BENCH:-${root}/build/benchmarks/bench_physics}"
if [[ ! -x "${bench}" ]]; then
  echo "physics_ratio.sh: ${bench} not found; build it with: make -C build bench_physics" >&2
  exit 1
fi

json="$(mktemp)"
trap 'rm -f "${json}"' EXIT
"${bench}" --benchmark_format=json --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true "$@" >"${json}"

python3 - "${json}" <<'PY'
import json
import sys

with open(sys.argv[1]) as f:
    runs = json.load(f)["benchmarks"]
# median aggregates by run name, e.g. "BM_UmvStepWorlds_ODE/real_time/threads:2"
median = {r["run_name"]: r for r in runs if r.get("aggregate_name") == "median"}

def need(name):
    if name not in median:
        sys.exit(f"physics_ratio.sh: no median for {name} in the benchmark output")
    return median[name]

def to_us(r, key):
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[r["time_unit"]]
    return r[key] * scale

ode = need("BM_UmvStep_ODE")["us_per_step"]
mj = need("BM_UmvStep_MuJoCo")["us_per_step"]
print(f"ODE     step: {ode:8.3f} us/step ({1e6 / ode / 1e3:7.1f} k steps/s)")
print(f"MuJoCo  step: {mj:8.3f} us/step ({1e6 / mj / 1e3:7.1f} k steps/s)")
print(f"ratio ODE/MuJoCo: {ode / mj:.3f}")

reset_ode = to_us(need("BM_UmvReset_ODE"), "cpu_time")
reset_mj = to_us(need("BM_UmvReset_MuJoCo"), "cpu_time")
print(f"reset ODE: {reset_ode:.3f} us, MuJoCo (light, with mj_forward): {reset_mj:.3f} us")

one = need("BM_UmvStepWorlds_ODE/real_time/threads:1")["items_per_second"]
two = need("BM_UmvStepWorlds_ODE/real_time/threads:2")["items_per_second"]
print(f"ODE worlds: 1 thread {one / 1e3:.1f} k steps/s, 2 threads {two / 1e3:.1f} k steps/s, "
      f"scaling {two / one:.3f}x (efficiency {two / one / 2:.1%})")
PY
