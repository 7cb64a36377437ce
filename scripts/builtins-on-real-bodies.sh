#!/usr/bin/env bash
# Each built-in garment on the three animated real bodies of issue 15 (CesiumMan, raylib's robot
# walking, the Kenney FBX in centimetres), 300 frames at the library's defaults, as a Markdown
# table: exit code, peak and last-frame strain, deepest penetration, median frame time and the
# warnings. docs/limitations.md quotes it.
# Usage: scripts/builtins-on-real-bodies.sh [build-dir]   (CLOTHSIM_DATA_DIR, default ../shared/data)
set -uo pipefail
. "$(dirname "$0")/demo-on-shared-data.sh" "$@"
bodies=(
  "cesium|$data/khronos-gltf/CesiumMan/CesiumMan.glb"
  "robot|$data/raylib/robot.glb --clip Robot_Walking"
  "kenney|$data/ufbx/maya_kenney_character_7700_binary.fbx --body-units cm"
)
for entry in "${bodies[@]}"; do
  name=${entry%%|*}
  read -r -a args <<< "${entry#*|}"
  for garment in skirt cape tube tshirt trousers; do
    "$demo" --body "${args[@]}" "${demo_args[@]}" --garment "$garment" --frames 300 --quiet --stats-json "$out/$name-$garment.json" \
      > "$out/$name-$garment.log" 2>&1
    echo $? > "$out/$name-$garment.rc"
  done
done
python3 - "$out" <<'PY'
import glob, json, os, sys
d = sys.argv[1]
print("| body | garment | exit | peak strain | end strain | penetration (mm) | ms/frame | warnings |")
print("|---|---|---|---|---|---|---|---|")
for rc_path in sorted(glob.glob(os.path.join(d, "*.rc"))):
    key = os.path.basename(rc_path)[:-3]
    body, garment = key.split("-", 1)
    rc = open(rc_path).read().strip()
    stats = os.path.join(d, key + ".json")
    if rc != "0" or not os.path.exists(stats):
        reason = open(os.path.join(d, key + ".log")).read().strip().splitlines()
        print(f"| {body} | {garment} | {rc} | | | | | {reason[-1] if reason else ''} |")
        continue
    j = json.load(open(stats))
    warnings = ", ".join(w.split(":")[0] for w in j["warnings"] if not w.startswith(("body:", "fitted proxies")))
    print(f"| {body} | {garment} | 0 | {j['peak_strain']:.2f} | {j['max_strain']:.2f} | {1000 * j['max_penetration_m']:.1f} | "
          f"{j['ms_per_frame_median']:.2f} | {warnings} |")
PY
