#!/usr/bin/env bash
# Issue 21's poncho: diffavatar's 8504-vertex poncho fitted onto CesiumMan (--fit), simulated at
# its own resolution and at about 1000, 2000 and 4000 vertices (--sim-vertices), the poncho drawn
# on the coarse mesh, on flat triangles, on curved patches (--render-curved), and on flat triangles
# with the detail learned from 140 frames before the run (--render-detail 140, 1000 and 2000
# vertices). Three rounds alternating the nine runs, 120 frames each; a Markdown table of the median frame time
# (render-mesh update included), its ratio to the full mesh's, peak strain, and the RMS distance
# of the drawn poncho at frame 120 to the full-resolution one.
# Usage: scripts/sim-vertices.sh [build-dir]   (CLOTHSIM_DATA_DIR, default ../shared/data)
set -uo pipefail
. "$(dirname "$0")/demo-on-shared-data.sh" "$@"
args=(--body "$data/khronos-gltf/CesiumMan/CesiumMan.glb" --garment "$data/diffavatar/poncho.obj" --fit --frames 120 --quiet)
for round in 1 2 3; do
  for n in full 1000 2000 4000 1000c 2000c 4000c 1000d 2000d; do
    extra=()
    case $n in
      full) ;;
      *c) extra=(--sim-vertices "${n%c}" --render-curved) ;;
      *d) extra=(--sim-vertices "${n%d}" --render-detail 140) ;;
      *) extra=(--sim-vertices "$n") ;;
    esac
    mkdir -p "$out/$n"
    "$demo" "${args[@]}" "${extra[@]}" --stats-json "$out/$n/$round.json" --export "$out/$n/frame_%04d.obj" > /dev/null 2>&1 ||
      echo "round $round, $n: exit $?" >&2
  done
done
python3 - "$out" <<'PY'
import json, math, os, statistics, sys
d = sys.argv[1]
def last_frame(n):
    frames = sorted(f for f in os.listdir(os.path.join(d, n)) if f.endswith(".obj"))
    return [tuple(map(float, l.split()[1:4])) for l in open(os.path.join(d, n, frames[-1])) if l.startswith("v ")]
names = ["full", "1000", "2000", "4000", "1000c", "2000c", "4000c", "1000d", "2000d"]
full = last_frame("full")
rows = {}
for n in names:
    runs = [json.load(open(os.path.join(d, n, f"{r}.json"))) for r in (1, 2, 3)]
    rows[n] = (statistics.median(j["ms_per_frame_median"] for j in runs), runs[0])
print("| simulated | drawn on | drawn | ms/frame (median of 3) | × full | peak strain | RMS to full at frame 120 (mm) |")
print("|---|---|---|---|---|---|---|")
for n in names:
    ms, j = rows[n]
    x = last_frame(n)
    rms = math.sqrt(sum(sum((a - b) ** 2 for a, b in zip(p, q)) for p, q in zip(x, full)) / len(full)) if len(x) == len(full) else float("nan")
    drawn_on = {"c": "curved patches", "d": "flat triangles + detail"}.get(n[-1], "flat triangles")
    print(f"| {j['vertices']} | {drawn_on} | {j['render_vertices']} | {ms:.3f} | {ms / rows['full'][0]:.2f} | {j['peak_strain']:.2f} | {1000 * rms:.1f} |")
PY
