#!/usr/bin/env bash
# The core without assimp: configures the library with -DCLOTHSIM_WITH_IMPORT=OFF while CMake is
# forbidden to find assimp, builds and installs it into a prefix of its own, then builds and runs
# the consumer project (tests/consumer: its own program, hello_clothsim.cpp, the README's example)
# against that prefix, with assimp forbidden there too.
#   scripts/check-core-build.sh [build-dir]   (default build-core)
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p "${1:-build-core}"
dir="$(cd "${1:-build-core}" && pwd)"
no_assimp=-DCMAKE_DISABLE_FIND_PACKAGE_assimp=ON

cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DCLOTHSIM_WITH_IMPORT=OFF "$no_assimp" \
  -DCLOTHSIM_BUILD_TESTS=OFF -DCLOTHSIM_BUILD_EXAMPLES=OFF -DCLOTHSIM_BUILD_BENCHMARKS=OFF
cmake --build "$dir" -j2
cmake -DBUILD_DIR="$dir" -DSOURCE_DIR="$PWD/tests/consumer" -DWORK_DIR="$dir/consumer" -DCONFIG=Release \
  -DREADME="$PWD/README.md" -DHELLO="$PWD/examples/hello_clothsim.cpp" \
  "-DCONSUMER_ARGS=-DEXPECT_IMPORT=0;$no_assimp" -P tests/consumer/run_consumer_test.cmake
if nm -C "$dir/libclothsim.a" | grep -q ' U .*Assimp'; then
  echo "check-core-build: libclothsim.a still refers to assimp" >&2
  exit 1
fi
echo "check-core-build: the library without assimp installs, and a consumer builds and runs against it"
