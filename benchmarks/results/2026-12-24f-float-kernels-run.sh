#!/usr/bin/env bash
# XPBD's float passes (KernelPath::kFloat, --set float_kernels=1) against the default double
# passes (kAuto: AVX2, the scalar reference's bits), three rounds alternating the two, one pinned
# core, address-space randomisation off. Rows: the flags at 1 and 4 substeps x 1 and 2 passes, the
# character and the legs at the same, 300 frames each; then BM_XpbdPass (ns per particle per pass).
# Usage: BUILD=build benchmarks/results/2026-12-24f-float-kernels-run.sh > out.txt
set -euo pipefail
BUILD=${BUILD:-build}
for round in 1 2 3; do
  for fk in 0 1; do
    for scene in s1-flag-32 s1-flag-128 character s3-legs; do
      echo "# round $round float_kernels=$fk $scene"
      setarch x86_64 -R taskset -c 1 "$BUILD/benchmarks/clothsim-bench" --scene "$scene" --engine clothsim --integrator xpbd \
        --substeps 1,4 --iterations 1,2 --repeats 1 --frames 300 --warmup 30 --set float_kernels=$fk 2>/dev/null | tail -n +2
    done
  done
done
echo "# BM_XpbdPass"
setarch x86_64 -R taskset -c 1 "$BUILD/benchmarks/clothsim-micro" --benchmark_filter=BM_XpbdPass --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true 2>/dev/null | grep median
