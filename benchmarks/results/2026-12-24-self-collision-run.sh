#!/usr/bin/env bash
# Self-collision, two builds side by side: BASE (95eed1c, the tree walked once per particle) and
# NEW (the pair walk, the edge-edge test, --self-interval), three alternating rounds on core 1 with
# address-space randomisation off: the character scene off / on / with the edge test / every 4th
# substep / in a 10 m/s wind, the cape in that wind with and without the edge test, and s4-pile at
# 4 and 8 substeps with and without it. Prints the Markdown table of 2026-12-24-self-collision.md.
# Usage: BASE=/path/to/base/build NEW=build 2026-12-24-self-collision-run.sh
set -euo pipefail
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
runs=(
  "character-off|--scene character --frames 300 --no-self-collision"
  "character|--scene character --frames 300 --self-collision"
  "character-edges|--scene character --frames 300 --self-collision --self-edges"
  "character-interval-4|--scene character --frames 300 --self-collision --self-interval 4"
  "character-wind-10|--scene character --frames 300 --wind 10,0,0 --self-collision"
  "cape-wind-10|--scene character --garment cape --frames 300 --wind 10,0,0 --self-collision"
  "cape-wind-10-edges|--scene character --garment cape --frames 300 --wind 10,0,0 --self-collision --self-edges"
  "s4-pile|--scene s4-pile --frames 240"
  "s4-pile-edges|--scene s4-pile --frames 240 --self-edges"
  "s4-pile-8-substeps|--scene s4-pile --frames 240 --substeps 8"
  "s4-pile-8-substeps-edges|--scene s4-pile --frames 240 --substeps 8 --self-edges"
)
for round in 1 2 3; do
  for build in base new; do
    demo="$NEW/examples/clothsim-demo"
    [ "$build" = base ] && demo="$BASE/examples/clothsim-demo"
    for entry in "${runs[@]}"; do
      name=${entry%%|*}
      read -r -a args <<< "${entry#*|}"
      [ "$build" = base ] && [[ "$name" == *interval* || "$name" == *edges* ]] && continue  # flags the base lacks
      setarch x86_64 -R taskset -c 1 "$demo" "${args[@]}" --quiet --stats-json "$out/$build-$name-$round.json" > /dev/null
    done
  done
done
python3 - "$out" "${runs[@]}" <<'PY'
import json, os, statistics, sys
d, runs = sys.argv[1], [r.split("|")[0] for r in sys.argv[2:]]
def rows(build, name):
    return [json.load(open(os.path.join(d, f"{build}-{name}-{r}.json"))) for r in (1, 2, 3) if os.path.exists(os.path.join(d, f"{build}-{name}-{r}.json"))]
off = {b: statistics.median(j["ms_per_frame_median"] for j in rows(b, "character-off")) for b in ("base", "new")}
print("| run | build | ms/frame (median of 3) | × character off | crossing pairs, worst frame | last frame | peak strain |")
print("|---|---|---|---|---|---|---|")
for name in runs:
    for b in ("base", "new"):
        js = rows(b, name)
        if not js:
            continue
        ms = statistics.median(j["ms_per_frame_median"] for j in js)
        ratio = f"{ms / off[b]:.2f}" if name.startswith("character") and "wind" not in name else ""
        j = js[0]
        print(f"| {name} | {b} | {ms:.3f} | {ratio} | {j['self_intersections_max']} | {j['self_intersections_last']} | {j['peak_strain']:.3f} |")
PY
