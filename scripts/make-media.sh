#!/usr/bin/env bash
# The README's moving picture and its grid of real characters, made from the viewer:
#   docs/images/character-walk-wind.gif  the default scene (procedural, no files needed) walking
#                                        in a 4 m/s wind: --record frames → ImageMagick GIF
#   docs/images/real-characters.png      CesiumMan and raylib's robot in the built-in skirt, and
#                                        MakeHuman's body in two of its own suits (needs
#                                        CLOTHSIM_DATA_DIR, default ../shared/data; skipped without)
# Needs a build (cmake --build build) and ./scripts/install-deps.sh --media; runs under Xvfb.
#   scripts/make-media.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
viewer="$build/examples/clothsim-viewer"
data="${CLOTHSIM_DATA_DIR:-../shared/data}"
out=docs/images
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
./scripts/install-deps.sh --media >/dev/null

# 150 frames at 60 Hz, every second frame kept: 75 frames of 1/30 s, 480 × 270.
xvfb-run -a "$viewer" --wind 4,0,2 --frames 150 --size 480 --record "$work/walk"
convert -delay 3.33 -loop 0 $(ls "$work"/walk/frame_*.png | awk 'NR % 2 == 0') \
  -colors 96 -layers Optimize "$out/character-walk-wind.gif"
echo "make-media: $out/character-walk-wind.gif ($(du -k "$out/character-walk-wind.gif" | cut -f1) KB)"

if [ ! -d "$data" ]; then
  echo "make-media: $data not found: no real-characters grid (set CLOTHSIM_DATA_DIR)"
  exit 0
fi
mh=(--body "$data/makehuman/3dobjs/base.obj" --body-units dm --body-rig "$data/mpfb2/rigs/rig.cmu_mb.json"
    --body-weights "$data/mpfb2/rigs/weights.cmu_mb.json" --clip "$data/cmu-mocap/12_03.bvh")
shot() { local name=$1; shift; xvfb-run -a "$viewer" "$@" --frames 90 --size 480 --screenshot "$work/$name.png"; }
shot cesium --body "$data/khronos-gltf/CesiumMan/CesiumMan.glb" --garment skirt
shot robot --body "$data/raylib/robot.glb" --clip Robot_Walking --garment skirt
shot suit01 "${mh[@]}" --garment "$data/makehuman/clothes/female_elegantsuit01/female_elegantsuit01.mhclo"
shot suit04 "${mh[@]}" --garment "$data/makehuman/clothes/male_casualsuit04/male_casualsuit04.mhclo"
for name in cesium robot suit01 suit04; do  # the middle 240 × 270 of each: the character
  convert "$work/$name.png" -gravity center -crop 240x270+0+0 +repage "$work/$name-crop.png"
done
montage "$work"/{cesium,robot,suit01,suit04}-crop.png -tile 4x1 -geometry +0+0 "$out/real-characters.png"
echo "make-media: $out/real-characters.png"
