#!/usr/bin/env bash
# Every integrator's default rows (clothsim-bench's substeps and iterations per integrator), and
# XPBD's with the float passes as the integrator "xpbd-float", on s1-flag-32, the character and
# s3-legs, one pinned core, address-space randomisation off, Bullet's rows in the same run; then
# the three Pareto plots (time against the scene's error measure) into docs/images.
# Usage: BUILD=build benchmarks/results/2026-12-25-pareto-run.sh > benchmarks/results/2026-12-25-pareto.csv
set -euo pipefail
BUILD=${BUILD:-build}
here=$(cd "$(dirname "$0")" && pwd)
run() { setarch x86_64 -R taskset -c 1 "$@"; }
first=1
for scene in s1-flag-32 character s3-legs; do
  for pass in all float; do
    if [ $pass = all ]; then args=(--engine all); else args=(--engine clothsim --integrator xpbd --set float_kernels=1); fi
    run "$BUILD/benchmarks/clothsim-bench" --scene $scene --repeats 3 "${args[@]}" 2>/dev/null |
      awk -F, -v OFS=, -v first=$first -v float=$([ $pass = float ] && echo 1 || echo 0) \
        'NR == 1 { if (first) print; next } { if (float) $3 = "xpbd-float"; print }'
    first=0
  done
done
