#!/usr/bin/env bash
# Builds opticap and runs its whole test suite:
#   1. the Release build with every unit, real-data and end-to-end test;
#   2. the same suite again under AddressSanitizer and UBSan;
#   3. the libFuzzer targets (clang) for a bounded number of runs.
# Installs missing Debian packages first (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh

jobs=$(nproc)
if [ ! -d ../shared/data ]; then
  echo "note: ../shared/data is missing; real-data tests will be reported as skipped" >&2
fi

echo "== build and test (Release)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 900

echo "== the suite under AddressSanitizer + UBSan"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOPTICAP_SANITIZE=ON \
  -DOPTICAP_BUILD_BENCH=OFF >/dev/null
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 900

echo "== fuzz targets (clang, libFuzzer)"
CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOPTICAP_FUZZ=ON \
  -DOPTICAP_SANITIZE=ON -DOPTICAP_BUILD_TESTS=ON -DOPTICAP_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target c3d_reader_fuzz bvh_reader_fuzz rig_file_fuzz frame_recording_fuzz
ctest --test-dir build-fuzz --output-on-failure -L fuzz --timeout 900
