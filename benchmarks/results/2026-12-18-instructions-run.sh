#!/usr/bin/env bash
# Instructions executed inside Garment::step (valgrind --tool=callgrind, counting only within
# clothsim::Garment::step*), the old build against the new, for every scene and integrator of
# clothsim-bench (each with its built-in configurations, the same list in both builds). Counts
# do not move with the machine's phases, which the timed side-by-sides do. The new build runs
# the character with --set ease_in=0 (8943733 has no ease-in; with it off both start from the
# same state: the hash columns say whether the two simulated the same thing).
# Usage: OLD=old/clothsim-bench NEW=new/clothsim-bench [SCENES=...] [INTEGRATORS=...] 2026-12-18-instructions-run.sh > out.csv
set -euo pipefail
count() {  # bench args... -> "instructions,hash"
  local log; log=$(mktemp)
  valgrind --tool=callgrind --toggle-collect='clothsim::Garment::step*' --callgrind-out-file=/dev/null "$@" \
    --engine clothsim --repeats 1 --warmup 1 --reference-substeps 1 > /dev/null 2> "$log"
  local ir; ir=$(grep -o 'Collected : [0-9]*' "$log" | grep -o '[0-9]*$')
  local hash; hash=$(grep -o 'hash [0-9a-f]*' "$log" | tail -1 | cut -d' ' -f2)
  rm -f "$log"
  echo "$ir,$hash"
}
echo "scene,integrator,frames,old_instructions,old_hash,new_instructions,new_hash,new_over_old"
# SCENES and INTEGRATORS narrow the rows (fast mass-spring on s1-flag-128 takes 8943733's build
# over an hour under callgrind).
for scene in ${SCENES:-character s1-flag-32 s1-flag-64 s1-flag-128 s2-drape s3-legs}; do
  for integrator in ${INTEGRATORS:-explicit-euler symplectic-euler verlet implicit-euler fast-mass-spring xpbd}; do
    frames=8
    case "$scene" in s1-flag-128) frames=3 ;; esac
    args=(--scene "$scene" --integrator "$integrator" --frames "$frames")
    extra=()
    [ "$scene" = character ] && extra=(--set ease_in=0)
    old=$(count "$OLD" "${args[@]}")
    new=$(count "$NEW" "${args[@]}" "${extra[@]}")
    ratio=$(awk -v a="${old%%,*}" -v b="${new%%,*}" 'BEGIN { printf "%.4f", b / a }')
    echo "$scene,$integrator,$frames,$old,$new,$ratio"
  done
done
