#!/usr/bin/env bash
# Issue 21, deliverable 2: the render mesh drawn on a coarse simulation against a fine simulation
# that tracks it (benchmarks/probes/tracked_embedding_error.cpp), on flat triangles, on curved
# patches, and with the detail learned from the first frames (train_render_detail), over held-out
# frames only: the walk's later frames, then the same frames in a 3 m/s wind training never saw.
# Usage: BUILD=build benchmarks/results/2026-12-25b-render-detail-run.sh > benchmarks/results/2026-12-25b-render-detail.txt
set -euo pipefail
BUILD=${BUILD:-build}
D=${CLOTHSIM_DATA_DIR:-../shared/data}
probe=/tmp/tracked_embedding_error
g++ -std=c++17 -O2 -Iinclude -Isrc -Iexamples -Iexamples/scenes -isystem /usr/include/eigen3 \
  benchmarks/probes/tracked_embedding_error.cpp examples/scene_options.cpp \
  "$BUILD/examples/scenes/libclothsim_scenes.a" "$BUILD/libclothsim.a" \
  -lfcl -lccd -loctomap -loctomath -lassimp -pthread -o $probe
for wind in 0 3; do
  for garment in skirt cape tshirt tube trousers; do
    echo "character $garment, test wind $wind m/s: $($probe --scene character --garment $garment --sim-vertices 300 \
      --lod-switch 1:0 --frames 300 --train-frames 230 --test-wind $wind)"
  done
done
if [ -f "$D/diffavatar/poncho.obj" ]; then
  echo "CesiumMan poncho (--fit): $($probe --body "$D/khronos-gltf/CesiumMan/CesiumMan.glb" --garment "$D/diffavatar/poncho.obj" \
    --garment-units cm --fit --sim-vertices 1000 --lod-switch 1:0 --frames 200 --train-frames 140)"
else
  echo "skipped the poncho: $D/diffavatar/poncho.obj not found (set CLOTHSIM_DATA_DIR)"
fi
