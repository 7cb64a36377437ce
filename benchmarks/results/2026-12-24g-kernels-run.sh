#!/usr/bin/env bash
# XPBD's per-particle loops in the solver's parts (tethers and speed clamp fused into the last
# loop; in float, the tethers on the float copies) against OLD (the build before them), three
# rounds alternating on one pinned core, address-space randomisation off: BM_XpbdPass per
# particle per pass, double and float; then whole frames of the character and the flags.
# Usage: OLD=/tmp/base/build NEW=build benchmarks/results/2026-12-24g-kernels-run.sh > out.txt
set -euo pipefail
OLD=${OLD:?old build dir} NEW=${NEW:-build}
run() { setarch x86_64 -R taskset -c 1 "$@"; }
micro() {
  run "$1/benchmarks/clothsim-micro" --benchmark_filter='BM_XpbdPass/n:(32|64|128)/passes:1' --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true 2>/dev/null | grep median | awk '{print $1, $NF, $(NF-1)}'
}
for round in 1 2 3; do
  echo "# round $round OLD"; micro "$OLD"
  echo "# round $round NEW"; micro "$NEW"
done
for round in 1 2 3; do
  for b in "$OLD" "$NEW"; do
    for fk in 0 1; do
      echo "# round $round build $b float_kernels=$fk"
      for scene in character s1-flag-32 s1-flag-128; do
        run "$b/benchmarks/clothsim-bench" --scene $scene --engine clothsim --integrator xpbd --substeps 1,4 --iterations 1,2 \
          --repeats 1 --frames 300 --warmup 30 --reference-substeps 1 --set float_kernels=$fk 2>/dev/null | tail -n +2 | cut -d, -f2-5,10,11,17
      done
    done
  done
done
