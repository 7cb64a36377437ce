#!/usr/bin/env bash
# Installs what a fresh Debian 12 / Ubuntu 22.04+ machine lacks to build, test and benchmark
# clothsim, and nothing else. Safe to run again: it only asks apt for missing packages.
#   --fuzz   also clang and its libFuzzer runtime (scripts/fuzz.sh)
#   --media  also ImageMagick, which turns the viewer's --record frames into the README's GIF
set -euo pipefail

packages=(
  build-essential cmake pkg-config      # compiler and build
  libeigen3-dev                         # linear algebra (public dependency)
  libfcl-dev libccd-dev                 # collision: broadphase, general shapes, continuous
  libassimp-dev                         # asset import
  libgtest-dev libgmock-dev             # tests
  libbenchmark-dev                      # micro-benchmarks
  libcli11-dev nlohmann-json3-dev       # command-line programs
  libbullet-dev                         # the peer engine in clothsim-bench
  libtbb-dev                            # the TBB job system of the tests and clothsim-bench (optional)
  libglfw3-dev libimgui-dev libgl-dev   # clothsim-viewer (GLFW, Dear ImGui with its backends, OpenGL)
  xvfb xauth                            # the viewer's offscreen screenshot test
  gnuplot-nox                           # the speed/accuracy plot (benchmarks/plot_pareto.sh)
  doxygen                               # the API reference (cmake --build build --target docs)
)

for option in "$@"; do
  case "$option" in
    --fuzz) packages+=(clang libclang-rt-dev) ;;  # Debian 12: clang 14 and libclang-rt-14-dev (libFuzzer, sanitizers)
    --media) packages+=(imagemagick) ;;
    *) echo "install-deps: unknown option $option" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: everything is installed"
  exit 0
fi

sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
