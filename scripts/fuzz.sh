#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan, contract checks on), replays every input
# under fuzz/regressions/ (each one crashed or hung an earlier build), then fuzzes each target
# from its generated seed corpus.
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [SEED]     (defaults 60 and 1; SEED 0 = random)
#   scripts/fuzz.sh --ci                            (fixed seed and execution counts, about 60 s
#                                                    per target: the same inputs on every run)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
seed="${2:-1}"
declare -A runs=([import]=-1 [step]=-1)  # -1: until the time is up
if [[ "$seconds" == "--ci" ]]; then
  seconds=300 seed=1
  runs=([import]=5000 [step]=25000)  # a time bound alone would make the inputs depend on speed
fi
build=build-fuzz

./scripts/install-deps.sh --fuzz
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCLOTHSIM_FUZZ=ON -DCLOTHSIM_ENABLE_ASSERTS=ON \
  -DCLOTHSIM_BUILD_TESTS=OFF -DCLOTHSIM_BUILD_EXAMPLES=OFF -DCLOTHSIM_BUILD_BENCHMARKS=OFF
cmake --build "$build" -j2

# assimp leaks inside its importers when it throws on a malformed file (see the file).
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp"
corpus="$build/corpus"
"$build/fuzz/make_corpus" "$corpus/import" "$corpus/step"
"$build/fuzz/fuzz_import" fuzz/regressions/import-*.bin
"$build/fuzz/fuzz_step" fuzz/regressions/step-*.bin
for target in import step; do
  echo "fuzz.sh: fuzz_$target for ${seconds} s or ${runs[$target]} runs (seed $seed)"
  "$build/fuzz/fuzz_$target" -seed="$seed" -max_total_time="$seconds" -runs="${runs[$target]}" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$build/fuzz_$target-" "$corpus/$target"
done
