#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, contract checks on), replays every input
# under fuzz/regressions/ (each one crashed or hung an earlier build), then fuzzes each target
# from its generated seed corpus.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [SEED] [TARGETS]   (defaults 60, 1, "import step asset makehuman";
#                                                           SEED 0 = random)
#   scripts/fuzz.sh --ci                            (fixed seeds and execution counts, 0.5–3 min
#                                                    per target: the same inputs on every run)
# FUZZ_SANITIZERS=undefined drops ASan (build-fuzz-undefined/): fuzz_import runs ~40x faster
# there, because ASan maps and faults in a fresh 16 MB buffer for every OBJ assimp reads.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
seed="${2:-1}"
targets="${3:-import step asset makehuman}"
sanitizers="${FUZZ_SANITIZERS:-address,undefined}"
declare -A runs=([import]=-1 [step]=-1 [asset]=-1 [makehuman]=-1)  # -1: until the time is up
declare -A seeds=()                        # per target, instead of SEED
if [[ "$seconds" == "--ci" ]]; then
  seconds=300
  runs=([import]=5000 [step]=25000 [asset]=20000 [makehuman]=20000)  # a time bound alone would make the inputs depend on speed
  # fuzz_step from seed 4 reaches twice the coverage of seed 1 in its 25 000 runs (4785 / 2396
  # on 026e29b; 5219 in 15 s from CI's fresh corpus at b11550e).
  seeds=([import]=1 [step]=4 [asset]=1 [makehuman]=1)
fi
build=build-fuzz
[[ "$sanitizers" == "address,undefined" ]] || build="build-fuzz-${sanitizers//,/-}"

./scripts/install-deps.sh --fuzz
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCLOTHSIM_FUZZ=ON -DCLOTHSIM_FUZZ_SANITIZERS="$sanitizers" -DCLOTHSIM_ENABLE_ASSERTS=ON \
  -DCLOTHSIM_BUILD_TESTS=OFF -DCLOTHSIM_BUILD_EXAMPLES=OFF -DCLOTHSIM_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j2

# assimp leaks inside its importers when it throws on a malformed file (see the file).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp"
corpus="$build/corpus"
"$build/fuzz/make_corpus" "$corpus/import" "$corpus/step" "$corpus/asset" "$corpus/makehuman"
"$build/fuzz/fuzz_import" fuzz/regressions/import-*.bin
"$build/fuzz/fuzz_step" fuzz/regressions/step-*.bin
if compgen -G "fuzz/regressions/asset-*.bin" >/dev/null; then "$build/fuzz/fuzz_asset" fuzz/regressions/asset-*.bin; fi
if compgen -G "fuzz/regressions/makehuman-*.bin" >/dev/null; then "$build/fuzz/fuzz_makehuman" fuzz/regressions/makehuman-*.bin; fi
# The first stack frame of a crash report that is not the sanitizer's, libFuzzer's or libc's.
first_own_frame() {
  grep -E '^ +#[0-9]+ ' "$1" | grep -vE '__sanitizer|fuzzer::|libc\.so|nptl/|raise|abort|__interceptor|__asan|__ubsan|libclang_rt|compiler-rt|operator new|malloc|calloc|realloc' | head -1 || true  # none (an out-of-memory report has no stack)
}

# Fuzzes one target for a time or a number of runs. A crash (or hang) whose top frame is inside
# Debian's assimp is a bug of that package: its input is kept under $build/assimp-crashes/ and the
# run goes on with the next seed. Any other crash fails the script.
fuzz_target() {
  local target=$1 left=$2 s=${seeds[$1]:-$seed} start=$SECONDS assimp=0 log="$build/fuzz_$target.log"
  mkdir -p "$build/assimp-crashes"
  while :; do
    local budget=$((seconds - (SECONDS - start)))
    ((budget > 0)) || break
    echo "fuzz.sh: fuzz_$target for ${budget} s or ${left} runs (seed $s)"
    rm -f "$build/fuzz_$target"-{crash,timeout,oom,leak}-*
    if "$build/fuzz/fuzz_$target" -seed="$s" -max_total_time="$budget" -runs="$left" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$build/fuzz_$target-" "$corpus/$target" >"$log" 2>&1; then
      grep -E "^Done|^stat::(number_of_executed_units|average_exec_per_sec)" "$log" || true
      break
    fi
    local artifact frame
    artifact=$(ls "$build/fuzz_$target"-{crash,timeout,oom,leak}-* 2>/dev/null | head -1 || true)
    frame=$(first_own_frame "$log")
    if [[ -z "$artifact" || "$frame" != *libassimp.so* ]]; then
      tail -60 "$log"
      echo "fuzz.sh: fuzz_$target crashed outside assimp; input: ${artifact:-none}" >&2
      exit 1
    fi
    assimp=$((assimp + 1))
    cp "$artifact" "$build/assimp-crashes/"
    echo "fuzz.sh: crash inside assimp kept as $build/assimp-crashes/$(basename "$artifact"): $(grep -m1 -E 'ERROR|assert' "$log")"
    if ((left > 0)); then
      local done_runs
      done_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
      left=$((left - ${done_runs:-0}))
      ((left > 0)) || break
    fi
    s=$((s + 1))
  done
  echo "fuzz.sh: fuzz_$target done, no crash in clothsim; $assimp inside assimp"
}

for target in $targets; do
  fuzz_target "$target" "${runs[$target]}"
done
