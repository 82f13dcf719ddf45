#!/usr/bin/env bash
# Installs every Debian package LineRides-CPU needs. A no-op when all are present.
# Usage: scripts/setup.sh            (run as root, or with sudo available)
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config git
  libode-dev libccd-dev libeigen3-dev          # physics (engine/) and linear algebra
  libfastrtps-dev libfastcdr-dev fastddsgen    # DDS service (service/, idl/)
  cyclonedds-dev cyclonedds-tools              # another DDS implementation: the interop test
  libyaml-cpp-dev                              # parameter, stunt and config files
  libcli11-dev                                 # the umv command line
  nlohmann-json3-dev                           # JSON reports and logs
  libspdlog-dev libfmt-dev                     # logging and formatting
  googletest libgtest-dev libgmock-dev         # tests
  libbenchmark-dev                             # benchmarks
  libonnx-dev libprotobuf-dev                  # umv export --onnx (rl/tools/src/onnx_export.cc)
  coinor-libipopt-dev                          # umv guideline trajopt (trajopt/): IPOPT
  openssl                                      # umv security init (service/security.cc)
  libopenmpi-dev openmpi-bin                   # mpirun -np K umv train (rl/distributed.h)
  python3-onnx python3-numpy                   # its test: ONNX checker, numpy evaluation
  chromium                                     # umv report's test renders the HTML headless
  libmujoco-dev libqhull-dev                   # MuJoCo: comparison benchmark only (its CMake
                                               # config names libqhull-dev's include folder)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm fetches three.js for umv replay's page; Debian's npm unless an npm is already there
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if ((${#missing[@]} == 0)); then
  echo "setup: all packages present"
else
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js at the version web/package-lock.json pins; the build inlines it into umv replay
cd "$(dirname "$0")/.."
if [[ ! -f web/node_modules/three/build/three.module.min.js ]]; then
  echo "setup: npm ci in web/ (three.js for umv replay)"
  npm ci --prefix web --no-audit --no-fund --loglevel=error
fi
echo "setup: done"
