#!/usr/bin/env bash
# The real garment/body pairs of issue 17, fitted (`clothsim-demo --fit`) and walked 300 frames,
# as a Markdown table: the fit (time, scale, grading, vertices inside the body mesh and the
# deepest, stretch against the authored shape, whether the neck and sleeve openings surround
# their landmark) and the walk (exit, peak and last-frame strain, penetration, tight vertices,
# warnings). docs/fitting.md quotes it.
# Usage: scripts/real-pairs.sh [build-dir]   (CLOTHSIM_DATA_DIR, default ../shared/data)
set -uo pipefail
. "$(dirname "$0")/demo-on-shared-data.sh" "$@"
pairs=(
  "cesium+tshirt|--body $data/khronos-gltf/CesiumMan/CesiumMan.glb --garment $data/diffavatar/tshirt.obj"
  "robot+polo|--body $data/raylib/robot.glb --clip Robot_Walking --garment $data/diffavatar/polo.obj"
  "kenney+poncho|--body $data/ufbx/maya_kenney_character_7700_binary.fbx --body-units cm --garment $data/diffavatar/poncho.obj"
  "mannequin+tshirt|--scene character --garment $data/diffavatar/tshirt.obj"
  "cesium+casualsuit|--body $data/khronos-gltf/CesiumMan/CesiumMan.glb --garment $data/makehuman/clothes/male_casualsuit04/male_casualsuit04.obj"
)
for entry in "${pairs[@]}"; do
  name=${entry%%|*}
  read -r -a args <<< "${entry#*|}"
  "$demo" "${args[@]}" "${demo_args[@]}" --fit --frames 300 --quiet --stats-json "$out/$name.json" > "$out/$name.log" 2>&1
  echo $? > "$out/$name.rc"
done
python3 - "$out" "${pairs[@]}" <<'PY'
import json, os, sys
d = sys.argv[1]
print("| pair | exit | fit s | scale | grading | inside | deepest (mm) | stretch mean / max | openings around landmark | peak strain | end strain | penetration (mm) | tight | warnings |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for entry in sys.argv[2:]:
    name = entry.split("|")[0]
    rc = open(os.path.join(d, name + ".rc")).read().strip()
    stats = os.path.join(d, name + ".json")
    if rc != "0" and not os.path.exists(stats):
        reason = open(os.path.join(d, name + ".log")).read().strip().splitlines()
        print(f"| {name} | {rc} | | | | | | | | | | | | {reason[-1] if reason else ''} |")
        continue
    j = json.load(open(stats))
    f = j["fit"]
    around = ", ".join(f"{o['name']} {'yes' if o['surrounds_landmark'] else 'NO'} ({100 * o['error_m']:.1f} cm)"
                       for o in f["openings"] if o["matched"])
    warnings = ", ".join(w.split(":")[0] if not w.startswith("fit:") else w for w in j["warnings"]
                         if not w.startswith(("body:", "fitted proxies")) and "likely in" not in w)
    print(f"| {name} | {rc} | {f['seconds']:.2f} | {f['scale'] * f['unit_scale']:.4g} | {f['grading']:.3f} | "
          f"{f['inside_vertices']} of {j['vertices']} | {1000 * f['max_depth_m']:.1f} | {f['mean_stretch']:.3f} / {f['max_stretch']:.2f} | "
          f"{around} | {j['peak_strain']:.2f} | {j['max_strain']:.2f} | {1000 * j['max_penetration_m']:.1f} | {j['tight_vertices']} | {warnings} |")
PY
