#!/usr/bin/env bash
# Issue 19's thread checks, two builds side by side: per round, OLD then NEW, each with the
# ThreadPool and with oneTBB: s1-flag-128 (4 parts) at 1x1 and 4x1, the character at its defaults,
# s1-flag-32 at 1x1, and the 16-character crowd; 1 and 2 threads alternating per repeat inside
# each run. The stderr lines give each speed-up beside that of a trivially parallel loop measured
# in the same repeats; each round starts with the cores' round trip (benchmarks/probes/core_round_trip.cpp).
# Usage: [OLD=/tmp/base/build] NEW=build benchmarks/results/2026-12-24g-threads-run.sh > out.txt 2>&1
set -uo pipefail
OLD=${OLD:-} NEW=${NEW:-build}  # without OLD, the NEW build alone
g++ -std=c++17 -O2 -pthread benchmarks/probes/core_round_trip.cpp -o /tmp/core_round_trip
for round in 1 2 3; do
  /tmp/core_round_trip
  for b in $OLD "$NEW"; do
    for js in pool tbb; do
      echo "# round $round build $b job-system $js"
      B="$b/benchmarks/clothsim-bench"
      "$B" --scene s1-flag-128 --engine clothsim --integrator xpbd --substeps 1,4 --iterations 1 --solver-parts 4 \
        --threads 2 --job-system $js --repeats 3 --reference-substeps 1 2>&1 | grep "as fast"
      "$B" --scene character --engine clothsim --integrator xpbd --substeps 4 --iterations 2 --threads 2 --job-system $js \
        --repeats 3 --reference-substeps 1 2>&1 | grep "as fast"
      "$B" --scene s1-flag-32 --engine clothsim --integrator xpbd --substeps 1 --iterations 1 --threads 2 --job-system $js \
        --repeats 3 --reference-substeps 1 2>&1 | grep "as fast"
      "$B" --crowd 16 --threads 2 --job-system $js --repeats 3 --frames 60 --warmup 10 2>&1 | grep "throughput"
    done
  done
done
