#!/usr/bin/env bash
# The output stage's normals four vertices at a time, XPBD's runs regrouped by dependency depth,
# and XPBD's particle loops (prediction, velocities, speed clamp, the finiteness check, the
# output's conversion) four particles at a time, against OLD (ab0c59e, the head before them) and
# BASE (8943733, issue 20's reference), three rounds alternating on one pinned core,
# address-space randomisation off: s1-flag-32's XPBD 1x1 rows and Bullet's default row in the
# same run; BM_XpbdPass per particle per pass; then the bench hashes of OLD and NEW, which must
# agree (every change keeps the bits).
# Usage: BASE=<8943733 build> OLD=<ab0c59e build> NEW=build benchmarks/results/2026-12-25-solver-loops-run.sh > out.txt
set -euo pipefail
BASE=${BASE:?8943733 build dir} OLD=${OLD:?old build dir} NEW=${NEW:-build}
run() { setarch x86_64 -R taskset -c 1 "$@"; }
row() {  # build, then bench options: the first row's engine, integrator, substeps, iterations, median us, max strain
  local b=$1
  shift
  run "$b/benchmarks/clothsim-bench" --scene s1-flag-32 --repeats 3 "$@" 2>/dev/null | sed -n 2p | cut -d, -f1,3-5,10,11
}
micro() {
  run "$1/benchmarks/clothsim-micro" --benchmark_filter='BM_XpbdPass/n:(32|64|128)/passes:1' --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true 2>/dev/null | grep median | awk '{for (i = 1; i <= NF; ++i) if ($i ~ /^solve_ns/) print $1, $i}'
}
for round in 1 2 3; do
  echo "# round $round: s1-flag-32, BASE xpbd 1x1 (double), OLD and NEW xpbd 1x1 float, NEW xpbd 1x1 double, NEW bullet default"
  echo "BASE $(row "$BASE" --engine clothsim --integrator xpbd)"
  echo "OLD  $(row "$OLD" --engine clothsim --integrator xpbd --substeps 1 --iterations 1 --set float_kernels=1)"
  echo "NEW  $(row "$NEW" --engine clothsim --integrator xpbd --substeps 1 --iterations 1 --set float_kernels=1)"
  echo "NEW  $(row "$NEW" --engine clothsim --integrator xpbd --substeps 1 --iterations 1)"
  echo "NEW  $(row "$NEW" --engine bullet)"
done
for round in 1 2 3; do
  echo "# round $round OLD"; micro "$OLD"
  echo "# round $round NEW"; micro "$NEW"
done
echo "# hashes (scene, float_kernels, hash of the xpbd rows 1,4 substeps x 1,2 iterations): OLD, then NEW"
for b in "$OLD" "$NEW"; do
  for scene in character s1-flag-32 s3-legs s2-drape; do
    for fk in 0 1; do
      echo "$scene $fk $("$b/benchmarks/clothsim-bench" --scene $scene --engine clothsim --integrator xpbd --substeps 1,4 --iterations 1,2 \
        --repeats 1 --frames 300 --warmup 30 --reference-substeps 1 --set float_kernels=$fk 2>&1 | grep -o 'hash [0-9a-f]*')"
    done
  done
done
