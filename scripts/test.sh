#!/usr/bin/env bash
# Builds opticap and runs its whole test suite:
#   1. the Release build with every unit, real-data and end-to-end test;
#   2. the parser, file and command-line tests under AddressSanitizer and UBSan;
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

echo "== the parser, file and command-line tests under AddressSanitizer + UBSan"
# Every reader and writer (core, io), the command line on good and hostile
# files (tests/), and the scene files and capture writer (synthetic); the
# renderers' numeric unit tests run in the Release stage only, to keep CI
# within its time.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOPTICAP_SANITIZE=ON \
  -DOPTICAP_BUILD_BENCH=OFF >/dev/null
asan_targets=$(cmake --build build-asan --target help |
  sed -n 's/^\.\.\. \(\(core\|io\|tests\)_[a-z0-9_]*\|synthetic_capture_test\|synthetic_seeded_random_test\|opticap\)$/\1/p')
# shellcheck disable=SC2086
cmake --build build-asan -j"$jobs" --target $asan_targets
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j"$jobs" --output-on-failure --timeout 900 \
  -R '^(core|io|tests)/|^synthetic/(capture_test|seeded_random_test)[.]'

echo "== fuzz targets (clang, libFuzzer)"
CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DOPTICAP_FUZZ=ON \
  -DOPTICAP_SANITIZE=ON -DOPTICAP_BUILD_TESTS=ON -DOPTICAP_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j"$jobs" --target c3d_reader_fuzz bvh_reader_fuzz rig_file_fuzz frame_recording_fuzz \
  scene_file_fuzz
ctest --test-dir build-fuzz --output-on-failure -L fuzz --timeout 900
