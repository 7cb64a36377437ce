#!/usr/bin/env bash
# Instructions executed inside Garment::step (valgrind --tool=callgrind, counting only within
# clothsim::Garment::step*), the old build against the new, for the scenes and integrators of
# every row that the seven-round timed side-by-side (2026-12-17e-slow-rows.csv) put more than
# 5 % slower, and the rows the implicit-Euler fix changed. Instruction counts do not move with the machine's
# phases. The new build runs the character rows with --set ease_in=0: the old build has no
# ease-in, and with it off both start from the same state (the hash column says whether the
# two runs simulated the same thing).
# Usage: OLD=old/clothsim-bench NEW=new/clothsim-bench 2026-12-17e-instructions-run.sh > out.csv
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
# 8943733's bench has no --substeps: each (scene, integrator) runs its built-in configurations
# (the same list in both builds), and the count is over all of them.
echo "scene,integrator,frames,old_instructions,old_hash,new_instructions,new_hash,new_over_old"
while read -r scene integrator frames; do
  args=(--scene "$scene" --integrator "$integrator" --frames "$frames")
  extra=()
  [ "$scene" = character ] && extra=(--set ease_in=0)
  old=$(count "$OLD" "${args[@]}")
  new=$(count "$NEW" "${args[@]}" "${extra[@]}")
  ratio=$(awk -v a="${old%%,*}" -v b="${new%%,*}" 'BEGIN { printf "%.4f", b / a }')
  echo "$scene,$integrator,$frames,$old,$new,$ratio"
done <<'ROWS'
s1-flag-32 xpbd 30
s1-flag-64 symplectic-euler 10
s1-flag-64 implicit-euler 30
s2-drape implicit-euler 30
ROWS
