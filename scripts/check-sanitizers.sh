#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer, with the library's
# contract checks (CLOTHSIM_ASSERT) on. -O1 keeps stack traces readable and the run short.
#   scripts/check-sanitizers.sh [BUILD_DIR]            (default build-asan)
# --thread: the job-system and crowd tests (tests/test_jobs.cpp: the thread pool, and a test-only
# job system that shuffles tasks over threads of its own) under ThreadSanitizer; without TBB,
# whose Debian build is not instrumented.
#   scripts/check-sanitizers.sh --thread [BUILD_DIR]   (default build-tsan)
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--thread" ]; then
  build="${2:-build-tsan}"
  ./scripts/install-deps.sh
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
    -DCLOTHSIM_SANITIZE=thread -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON -DCLOTHSIM_ENABLE_ASSERTS=ON -DCLOTHSIM_BUILD_BENCHMARKS=OFF -DCLOTHSIM_BUILD_EXAMPLES=OFF
  cmake --build "$build" -j2 --target test_jobs
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 "$build/tests/test_jobs"
  exit 0
fi
build="${1:-build-asan}"

./scripts/install-deps.sh
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCLOTHSIM_SANITIZE=ON -DCLOTHSIM_ENABLE_ASSERTS=ON -DCLOTHSIM_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j2
# Any report aborts the test that made it (UBSan too: -fno-sanitize-recover in the build).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$build" --output-on-failure -j2
