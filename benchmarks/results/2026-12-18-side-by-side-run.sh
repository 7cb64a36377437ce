#!/usr/bin/env bash
# Every clothsim row of clothsim-bench, 8943733 (OLD) against this build (NEW), the builds
# alternating per scene and integrator, three rounds, on core 1 with address-space randomisation
# off. NEW runs with --set ease_in=0 (8943733 has no ease-in; with it off both simulate the same
# frames, so the hashes agree). Prints one CSV row per bench row: the three times of each build,
# their medians, new / old and whether every hash agreed.
# Usage: OLD=old/clothsim-bench NEW=new/clothsim-bench 2026-12-18-side-by-side-run.sh > out.csv
set -euo pipefail
out=$(mktemp -d)
scenes="character s1-flag-32 s1-flag-64 s1-flag-128 s2-drape s3-legs"
integrators="xpbd implicit-euler fast-mass-spring symplectic-euler verlet explicit-euler"
for r in 1 2 3; do
  for scene in $scenes; do
    for integrator in $integrators; do
      for w in old new; do
        bin=$OLD; extra=()
        if [ "$w" = new ]; then bin=$NEW; extra=(--set ease_in=0); fi
        frames=100; [ "$scene" = s1-flag-128 ] && frames=30
        setarch x86_64 -R taskset -c 1 "$bin" --scene "$scene" --integrator "$integrator" --engine clothsim --repeats 1 \
          --frames "$frames" --warmup 20 --reference-substeps 1 "${extra[@]}" 2> /dev/null | tail -n +2 > "$out/$scene-$integrator-$w-$r.csv"
      done
    done
  done
done
python3 - "$out" <<'PY'
import csv, glob, os, statistics, sys
d = sys.argv[1]
rows = {}
for path in sorted(glob.glob(os.path.join(d, "*.csv"))):
    w, r = os.path.basename(path)[:-4].split("-")[-2:]
    for f in csv.reader(open(path)):
        key = (f[1], f[2], f[3], f[4])
        rows.setdefault(key, {}).setdefault(w, {})[int(r)] = (float(f[9]), f[16])
print("scene,integrator,substeps,iterations,old_us_r1,old_us_r2,old_us_r3,new_us_r1,new_us_r2,new_us_r3,old_median,new_median,new_over_old,same_hash")
for key, b in rows.items():
    if len(b.get("old", {})) != 3 or len(b.get("new", {})) != 3:
        continue
    old = [b["old"][r][0] for r in (1, 2, 3)]
    new = [b["new"][r][0] for r in (1, 2, 3)]
    same = all(b["old"][r][1] == b["new"][r][1] for r in (1, 2, 3))
    mo, mn = statistics.median(old), statistics.median(new)
    print(",".join(list(key) + ["%.1f" % t for t in old + new] + ["%.1f" % mo, "%.1f" % mn, "%.3f" % (mn / mo), str(same).lower()]))
PY
