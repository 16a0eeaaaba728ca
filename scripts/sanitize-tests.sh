#!/usr/bin/env bash
# A small set of fast tests (the checkpoint loader, its untrusted-input checks, the still
# particles and the fused kick, the vector drift bookkeeping, the io readers and writers) built with -fsanitize=address,undefined and run: a
# heap or stack overflow, a use after free, a leak or undefined behaviour fails them, even where
# the Release build happens to pass.
#
#   scripts/sanitize-tests.sh
#
# Environment: SAN_BUILD (build folder, default build-asan), SAN_CXX (compiler, default
# clang++, else g++), SAN_JOBS (build jobs, default nproc).
# Exit status: ctest's (0 when every test passed clean).
# The targets are few on purpose: every sanitized test compiles on its own (7 of these take
# about 8 CPU minutes with clang 14, 2.5 of them test_checkpoint.cpp; the tests then run
# in under a minute), and CI runs this after the whole Release suite (scripts/run-tests.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${SAN_BUILD:-build-asan}
# clang++ by default: it compiles these sanitized tests several times faster than g++ 12
# (whose ASan+UBSan build of test_checkpoint.cpp alone takes over 3.5 CPU minutes).
cxx=${SAN_CXX:-clang++}
if ! command -v "$cxx" >/dev/null; then
  echo "sanitize-tests.sh: WARNING: $cxx not found, building with g++ (slower)" >&2
  cxx=g++
fi
jobs=${SAN_JOBS:-$(nproc)}
targets=(engine_test_checkpoint engine_test_checkpoint_untrusted
         engine_test_still engine_test_drift_bookkeeping io_test_binary io_test_replace_file io_test_lammps_dump io_test_csv_vtk
         io_test_contacts_csv io_test_lammps_deck)
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# -O1: the sanitized code stays fast enough for the physics the checkpoint tests run.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DGRAINLINE_BUILD_TESTS=ON -DGRAINLINE_BUILD_EXAMPLES=OFF -DGRAINLINE_BUILD_BENCHMARKS=OFF \
  -DGRAINLINE_TEST_SET="$(IFS=';'; echo "${targets[*]}")" >/dev/null
cmake --build "$build" -j"$jobs" --target grainline_test_set
# halt_on_error: the first report fails the test; a UBSan report prints its stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
ctest --test-dir "$build" -j"$jobs" --output-on-failure --timeout 600 -R '^(engine/(checkpoint|still particles|fused kick|drift bookkeeping)|io/)'
