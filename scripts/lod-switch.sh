#!/usr/bin/env bash
# Issue 21's level-of-detail switch in the middle of a walk: the garment simulated at one level,
# switched at frame 60 to another (clothsim-demo --lod-switch 60:N), drawn as given throughout,
# against the same run without the switch. Per case, the largest over the drawn vertices of
#   pop:    its motion over the switch frame beyond the larger of its motions over the frames
#           either side (a jump shows at one frame; a level that moves differently does not);
#   strict: its motion over the switch frame beyond the unswitched run's over the same frame.
# Cases: the mannequin's skirt (1008 -> 500 -> back via a second run at 500 -> 1008), and
# diffavatar's poncho fitted onto CesiumMan (--fit) at 1000 simulated vertices -> 2000 and the
# full 8504 -> 1000.
# Usage: scripts/lod-switch.sh [build-dir]   (CLOTHSIM_DATA_DIR, default ../shared/data)
set -uo pipefail
. "$(dirname "$0")/demo-on-shared-data.sh" "$@"
poncho=(--body "$data/khronos-gltf/CesiumMan/CesiumMan.glb" --garment "$data/diffavatar/poncho.obj" --fit)
run() {  # name, demo flags...
  local name=$1
  shift
  mkdir -p "$out/$name"
  "$demo" "$@" --frames 64 --quiet --stats-json "$out/$name/stats.json" --export "$out/$name/frame_%04d.obj" > /dev/null 2>&1 ||
    echo "$name: exit $?" >&2
}
run skirt --scene character --garment skirt
run skirt-down --scene character --garment skirt --lod-switch 60:500
run skirt-coarse --scene character --garment skirt --sim-vertices 500
run skirt-up --scene character --garment skirt --sim-vertices 500 --lod-switch 60:0
run poncho-1000 "${poncho[@]}" --sim-vertices 1000
run poncho-up "${poncho[@]}" --sim-vertices 1000 --lod-switch 60:2000
run poncho-full "${poncho[@]}"
run poncho-down "${poncho[@]}" --lod-switch 60:1000
python3 - "$out" <<'PY'
import json, math, os, sys
d = sys.argv[1]
def frames(name):
    folder = os.path.join(d, name)
    return [[tuple(map(float, l.split()[1:4])) for l in open(os.path.join(folder, f)) if l.startswith("v ")]
            for f in sorted(f for f in os.listdir(folder) if f.endswith(".obj"))]
def motion(x, f, v):
    return math.dist(x[f][v], x[f - 1][v])
print("| case | simulated before → after | drawn | pop (mm) | strict (mm) | largest motion that frame (mm) |")
print("|---|---|---|---|---|---|")
F = 60
for name, ref in [("skirt-down", "skirt"), ("skirt-up", "skirt-coarse"), ("poncho-up", "poncho-1000"), ("poncho-down", "poncho-full")]:
    x, r = frames(name), frames(ref)
    j, jr = json.load(open(os.path.join(d, name, "stats.json"))), json.load(open(os.path.join(d, ref, "stats.json")))
    n = len(x[F])
    pop = max(motion(x, F, v) - max(motion(x, F - 1, v), motion(x, F + 1, v)) for v in range(n))
    strict = max(motion(x, F, v) - motion(r, F, v) for v in range(n))
    largest = max(motion(x, F, v) for v in range(n))
    print(f"| {name} | {j['vertices']} → {j['lod_vertices']} | {j['render_vertices']} | {1000 * pop:.1f} | {1000 * strict:.1f} | {1000 * largest:.1f} |")
PY
