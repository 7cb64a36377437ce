#!/usr/bin/env bash
# One garment on 1 and 2 threads (Garment::step with a JobSystem), side by side: every row is run
# on 1 thread and on 2, alternating per repeat (address-space randomisation off). s1-flag-128 with
# its XPBD pass whole (--solver-parts 1, the default) and in 4 parts; s1-flag-32 at one substep
# and one pass; the character scene at its own settings; then the 16-character crowd.
# Usage: BENCH=build/benchmarks/clothsim-bench 2026-12-17d-threads-run.sh > out.txt
set -euo pipefail
run() {
  echo "# setarch x86_64 -R $BENCH $*"
  setarch x86_64 -R "$BENCH" "$@" 2>&1 | grep -v "reference run"
}
for parts in 1 4; do
  run --scene s1-flag-128 --engine clothsim --integrator xpbd --substeps 1,2,4,8 --iterations 1 --solver-parts "$parts" \
      --threads 2 --job-system pool --repeats 5 --frames 300 --warmup 30
done
run --scene s1-flag-128 --engine clothsim --integrator xpbd --substeps 4 --iterations 1 --solver-parts 4 \
    --threads 2 --job-system tbb --repeats 5 --frames 300 --warmup 30
run --scene s1-flag-32 --engine clothsim --integrator xpbd --substeps 1 --iterations 1 --threads 2 --job-system pool \
    --repeats 5 --frames 300 --warmup 30
run --scene character --engine clothsim --integrator xpbd --substeps 4 --iterations 2 --threads 2 --job-system pool \
    --repeats 5 --frames 300 --warmup 30
run --crowd 16 --threads 2 --job-system pool --repeats 5 --frames 150 --warmup 30
