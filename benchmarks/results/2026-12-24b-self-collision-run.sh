#!/usr/bin/env bash
# Self-collision, two builds side by side: BASE (fee7e26: self-collision on every substep, the
# cape of 1 x 5 cm cells, the tube following the arms) and NEW (SelfCollisionSettings::
# clear_interval, the cape of square cells, the built-ins' follow_joints, s4-pile at 8 substeps
# with the edge test), three alternating rounds on core 1 with address-space randomisation off.
# Prints the Markdown table of 2026-12-24b-self-collision.md.
# Usage: BASE=/path/to/base/build NEW=build 2026-12-24b-self-collision-run.sh
set -euo pipefail
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
runs=(
  "character-off|--scene character --frames 300 --no-self-collision"
  "character|--scene character --frames 300 --self-collision"
  "character-edges|--scene character --frames 300 --self-collision --self-edges"
  "character-every-substep|--scene character --frames 300 --self-collision --self-clear-interval 1"
  "cape-wind-10|--scene character --garment cape --frames 300 --wind 10,0,0 --self-collision"
  "cape-wind-10-edges|--scene character --garment cape --frames 300 --wind 10,0,0 --self-collision --self-edges"
  "tube-under-cape|--scene character --garment tube --garment cape --frames 300 --self-collision"
  "s4-pile|--scene s4-pile --frames 240"
)
for round in 1 2 3; do
  for build in base new; do
    demo="$NEW/examples/clothsim-demo"
    [ "$build" = base ] && demo="$BASE/examples/clothsim-demo"
    for entry in "${runs[@]}"; do
      name=${entry%%|*}
      read -r -a args <<< "${entry#*|}"
      [ "$build" = base ] && [[ "$name" == *every-substep* ]] && continue  # the base has no --self-clear-interval
      setarch x86_64 -R taskset -c 1 "$demo" "${args[@]}" --quiet --stats-json "$out/$build-$name-$round.json" > /dev/null
    done
  done
done
python3 - "$out" "${runs[@]}" <<'PY'
import json, os, statistics, sys
d, runs = sys.argv[1], [r.split("|")[0] for r in sys.argv[2:]]
def rows(build, name):
    paths = [os.path.join(d, f"{build}-{name}-{r}.json") for r in (1, 2, 3)]
    return [json.load(open(p)) for p in paths if os.path.exists(p)]
off = {b: statistics.median(j["ms_per_frame_median"] for j in rows(b, "character-off")) for b in ("base", "new")}
print("| run | build | ms/frame (median of 3) | × character off | crossing pairs, worst frame | last frame | layer penetrations | peak strain |")
print("|---|---|---|---|---|---|---|---|")
for name in runs:
    for b in ("base", "new"):
        js = rows(b, name)
        if not js:
            continue
        ms = statistics.median(j["ms_per_frame_median"] for j in js)
        ratio = f"{ms / off[b]:.2f}" if name.startswith("character") else ""
        j = js[0]
        print(f"| {name} | {b} | {ms:.3f} | {ratio} | {j['self_intersections_max']} | {j['self_intersections_last']} | "
              f"{j['layer_penetrations_max']} | {j['peak_strain']:.3f} |")
PY
