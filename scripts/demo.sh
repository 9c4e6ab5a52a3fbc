#!/usr/bin/env bash
# Installs missing Debian packages, builds opticap and runs its main job.
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target opticap sample_take
./build/cli/opticap info build/sample/sample_take.c3d
