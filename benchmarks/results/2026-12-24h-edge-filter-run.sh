#!/usr/bin/env bash
# The edge pass's wide filter against OLD (the particle pass's masks before it): the collide
# stage per frame with edges off and on (BM_CollisionStage, 600 fixed frames), three rounds
# alternating on one pinned core, address-space randomisation off; then the final positions'
# hashes of both builds with edges on (xpbd, 1 and 4 substeps), which must agree.
# Usage: OLD=/tmp/base/build NEW=build benchmarks/results/2026-12-24h-edge-filter-run.sh > out.txt
set -euo pipefail
OLD=${OLD:?old build dir} NEW=${NEW:-build}
run() { setarch x86_64 -R taskset -c 1 "$@"; }
micro() {
  run "$1/benchmarks/clothsim-micro" \
    --benchmark_filter='BM_CollisionStage/(character|legs|drape)_(closed_form|edges)' 2>/dev/null |
    grep '^BM_' | awk '{for (i = 1; i <= NF; ++i) if ($i ~ /^collide_us=/) print $1, $i}'
}
for round in 1 2 3; do
  echo "# round $round OLD"; micro "$OLD"
  echo "# round $round NEW"; micro "$NEW"
done
echo "# hashes with edges on (scene, integrator, substeps, iterations, hash): OLD, then NEW"
for b in "$OLD" "$NEW"; do
  for scene in character s2-drape s3-legs; do
    "$b/benchmarks/clothsim-bench" --scene $scene --engine clothsim --integrator xpbd --substeps 1,4 --iterations 2 \
      --repeats 1 --frames 300 --reference-substeps 1 --set edges=1 2>/dev/null | tail -n +2 | cut -d, -f2-5,17
  done
done
