#!/usr/bin/env bash
# Builds opticap and runs its whole test suite:
#   1. the Release build with every unit, real-data and end-to-end test;
#   2. the parser, file and command-line tests under AddressSanitizer and UBSan,
#      and the libFuzzer targets for a bounded number of runs (one clang build).
# Installs missing Debian packages first (scripts/install-deps.sh).
set -euo pipefail
cd "$(dirname "$0")/.."

./scripts/install-deps.sh

jobs=$(nproc)
if [ ! -d ../shared/data ]; then
  echo "note: ../shared/data is missing; real-data tests will be reported as skipped" >&2
fi

# Ninja schedules the many small targets better than make's recursion; a
# build tree made earlier with another generator keeps it.
generator() {
  if [ -f "$1/CMakeCache.txt" ]; then return; fi
  echo "-G Ninja"
}
# The targets a build tree defines, one per line.
list_targets() {
  if [ -f "$1/build.ninja" ]; then
    ninja -C "$1" -t targets all | sed -n 's/^\([A-Za-z0-9_]*\): \(phony\|CXX_EXECUTABLE_LINKER.*\)$/\1/p'
  else
    cmake --build "$1" --target help | sed -n 's/^\.\.\. \([A-Za-z0-9_]*\)$/\1/p'
  fi
}

echo "== build and test (Release)"
# shellcheck disable=SC2046
cmake -S . -B build $(generator build) -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure --timeout 900

echo "== the parser, file and command-line tests under AddressSanitizer + UBSan, and the fuzz targets"
# One clang build serves both: every reader and writer (core, io), the
# command line on good and hostile files (tests/), the scene files and
# capture writer (synthetic), and the libFuzzer targets, all with ASan and
# UBSan. -O1 with line tables only keeps the build short and the reports
# readable. The renderers' numeric unit tests, and `opticap synth` rendering
# whole captures, run in the Release stage only, to keep CI within its time;
# so does `opticap calibrate` on a rendered session (the files it reads are
# io's, whose tests run here).
# shellcheck disable=SC2046
CXX=clang++ cmake -S . -B build-sanitize $(generator build-sanitize) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
  -DOPTICAP_SANITIZE=ON -DOPTICAP_FUZZ=ON -DOPTICAP_BUILD_BENCH=OFF >/dev/null
sanitize_targets=$(list_targets build-sanitize | sort -u |
  grep -E '^((core|io|tests)_[a-z0-9_]*|synthetic_capture_test|synthetic_seeded_random_test|opticap|[a-z0-9_]*_fuzz)$' |
  grep -v -E '^tests_cli_(synth|calibrate)_test$')
# shellcheck disable=SC2086
cmake --build build-sanitize -j"$jobs" --target $sanitize_targets
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-sanitize -j"$jobs" --output-on-failure --timeout 900 -LE fuzz \
  -R '^(core|io|tests)/|^synthetic/(capture_test|seeded_random_test)[.]' -E '^tests/cli_(synth|calibrate)_test[.]'
# Each fuzzer runs on one core, for a bounded number of runs or seconds; two
# at a time take half the time.
ctest --test-dir build-sanitize -j"$jobs" --output-on-failure -L fuzz --timeout 900
