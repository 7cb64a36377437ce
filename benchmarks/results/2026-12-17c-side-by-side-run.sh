#!/usr/bin/env bash
# Side by side on core 1 with address-space randomisation off, three rounds, builds alternating:
#  (a) s1-flag-128 implicit Euler: 8943733 (before the redesign), 9c60920 (the redesign, CG in
#      unfused passes) and bc49812 (the fused CG update);
#  (b) character XPBD: 938f755 (before the profiler zones) and bc49812 (with them, none installed).
# Usage: OLD=... REDESIGN=... PRE=... NEW=... 2026-12-17c-side-by-side-run.sh > out.csv
set -euo pipefail
run() { setarch x86_64 -R taskset -c 1 "$@"; }
echo "round,build,scene,integrator,substeps,iterations,us_per_frame_median"
for round in 1 2 3; do
  for build in OLD REDESIGN NEW; do
    run "${!build}" --scene s1-flag-128 --engine clothsim --integrator implicit-euler --repeats 1 --frames 100 --warmup 20 2>/dev/null |
      awk -F, -v r="$round" -v b="$build" 'NR > 1 { print r "," b "," $2 "," $3 "," $4 "," $5 "," $10 }'
  done
  for build in PRE NEW; do
    run "${!build}" --scene character --engine clothsim --integrator xpbd --repeats 1 --frames 300 --warmup 60 2>/dev/null |
      awk -F, -v r="$round" -v b="$build" 'NR > 1 { print r "," b "," $2 "," $3 "," $4 "," $5 "," $10 }'
  done
done
