#!/usr/bin/env bash
# Self-collision on and off, side by side, three alternating rounds on core 1: the s4-pile
# (240 frames, its own 8 substeps and edge test), the character scene (300 frames), the character
# in a 10 m/s wind, and the cape in that wind with the edge test, as a Markdown table: the most crossing triangle pairs in a frame after the first 10 and in the
# last frame, the median frame time of the rounds, the peak strain. Procedural scenes only.
# Usage: scripts/self-collision.sh [build-dir]
set -euo pipefail
build=${1:-build}
demo=$build/examples/clothsim-demo
[ -x "$demo" ] || { echo "no $demo: build first" >&2; exit 2; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
runs=(
  "s4-pile|--scene s4-pile --frames 240"
  "character|--scene character --frames 300"
  "character-wind-10|--scene character --frames 300 --wind 10,0,0"
  "cape-wind-10-edges|--scene character --garment cape --frames 300 --wind 10,0,0 --self-edges"
)
for round in 1 2 3; do
  for entry in "${runs[@]}"; do
    name=${entry%%|*}
    read -r -a args <<< "${entry#*|}"
    for mode in off on; do
      flag=--no-self-collision
      [ "$mode" = on ] && flag=--self-collision
      taskset -c 1 "$demo" "${args[@]}" "$flag" --quiet --stats-json "$out/$name-$mode-$round.json" > /dev/null
    done
  done
done
python3 - "$out" "${runs[@]}" <<'PY'
import json, os, statistics, sys
d = sys.argv[1]
print("| scene | self-collision | crossing pairs, worst frame | last frame | ms/frame (median of 3) | peak strain |")
print("|---|---|---|---|---|---|")
for entry in sys.argv[2:]:
    name = entry.split("|")[0]
    for mode in ("off", "on"):
        js = [json.load(open(os.path.join(d, f"{name}-{mode}-{r}.json"))) for r in (1, 2, 3)]
        ms = statistics.median(j["ms_per_frame_median"] for j in js)
        j = js[0]
        print(f"| {name} | {mode} | {j['self_intersections_max']} | {j['self_intersections_last']} | {ms:.3f} | {j['peak_strain']:.3f} |")
PY
