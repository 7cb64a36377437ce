#!/usr/bin/env bash
# How deep loose cloth goes into the body's own skinned mesh (the demo's max_body_penetration_m:
# generalised winding number > 0.5, depth to the nearest body triangle, worst frame after the
# first 10 of 300) next to what the proxies see (max_penetration_m), for the built-in garments on
# the mannequin and the skirt on two real bodies of ../shared/data (skipped when absent), as a
# Markdown table. Not timed. Usage: scripts/body-penetration.sh [build-dir] [data-dir]
set -euo pipefail
build=${1:-build}
data=${2:-${CLOTHSIM_DATA_DIR:-../shared/data}}
demo=$build/examples/clothsim-demo
[ -x "$demo" ] || { echo "no $demo: build first" >&2; exit 2; }
json=$(mktemp)
trap 'rm -f "$json"' EXIT
runs=(
  "mannequin, skirt|"
  "mannequin, skirt, 3 m/s wind|--wind 3,0,0"
  "mannequin, cape|--garment cape"
  "mannequin, tshirt|--garment tshirt"
  "mannequin, trousers|--garment trousers"
)
if [ -d "$data" ]; then
  runs+=("CesiumMan, skirt|--body $data/khronos-gltf/CesiumMan/CesiumMan.glb --garment skirt"
         "robot walking, skirt|--body $data/raylib/robot.glb --clip Robot_Walking --garment skirt")
else
  echo "($data absent: the real bodies are skipped)" >&2
fi
echo "| character, garment | into the body mesh (mm) | into the proxies (mm) |"
echo "|---|---|---|"
for entry in "${runs[@]}"; do
  read -r -a args <<< "${entry#*|}"
  "$demo" "${args[@]}" --frames 300 --quiet --stats-json "$json" > /dev/null
  python3 - "$json" "${entry%%|*}" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {1000 * j['max_body_penetration_m']:.1f} | {1000 * j['max_penetration_m']:.2f} |")
PY
done
