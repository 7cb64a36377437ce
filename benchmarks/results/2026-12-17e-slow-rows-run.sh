#!/usr/bin/env bash
# The scenes and integrators of the rows that the whole-run side-by-sides put more than 5 %
# slower, timed again with the builds alternating per group (old, new, seven times, minutes
# apart at most), on core 1, address-space randomisation off. The new build runs the character
# with --set ease_in=0 (8943733 has no ease-in; with it off both simulate the same frames: the
# hashes agree). Prints one CSV row per bench row: the seven times of each build, their medians
# and new / old.
# Usage: OLD=old/clothsim-bench NEW=new/clothsim-bench 2026-12-17e-slow-rows-run.sh > out.csv
set -euo pipefail
out=$(mktemp -d)
while read -r scene integrator frames; do
  for r in 1 2 3 4 5 6 7; do
    for w in old new; do
      bin=$OLD; extra=()
      if [ "$w" = new ]; then bin=$NEW; [ "$scene" = character ] && extra=(--set ease_in=0); fi
      setarch x86_64 -R taskset -c 1 "$bin" --scene "$scene" --integrator "$integrator" --engine clothsim --repeats 1 \
        --frames "$frames" --warmup 20 --reference-substeps 1 "${extra[@]}" 2> /dev/null | tail -n +2 > "$out/$scene-$integrator-$w-$r.csv"
    done
  done
done <<'ROWS'
character explicit-euler 100
character symplectic-euler 100
character xpbd 100
s1-flag-32 xpbd 100
s1-flag-64 symplectic-euler 100
s1-flag-64 verlet 100
s1-flag-64 xpbd 100
s1-flag-128 verlet 30
ROWS
python3 - "$out" <<'PY'
import csv, glob, os, statistics, sys
d = sys.argv[1]
rows = {}
for path in sorted(glob.glob(os.path.join(d, "*.csv"))):
    w, r = os.path.basename(path)[:-4].split("-")[-2:]
    for f in csv.reader(open(path)):
        key = (f[1], f[2], f[3], f[4])
        rows.setdefault(key, {}).setdefault(w, {})[int(r)] = (float(f[9]), f[16])
R = range(1, 8)
print("scene,integrator,substeps,iterations," + ",".join("old_us_r%d" % r for r in R) + "," + ",".join("new_us_r%d" % r for r in R) + ",old_median,new_median,new_over_old,same_hash")
for key, by in rows.items():
    old = [by["old"][r][0] for r in R]
    new = [by["new"][r][0] for r in R]
    same = by["old"][1][1] == by["new"][1][1]
    mo, mn = statistics.median(old), statistics.median(new)
    print(",".join(list(key) + [f"{t:.1f}" for t in old + new] + [f"{mo:.1f}", f"{mn:.1f}", f"{mn / mo:.3f}", str(same).lower()]))
PY
rm -rf "$out"
