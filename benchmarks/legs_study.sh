#!/usr/bin/env bash
# Why s3-legs converges slowly (issue 16): xpbd peak and end strain against substeps, with each
# candidate cause changed in turn, and against passes. One CSV on stdout: the bench's columns
# after a first "variant" column. Pin it to one core for the times, e.g.
#   taskset -c 0 benchmarks/legs_study.sh build > benchmarks/results/DATE-legs-study.csv
set -euo pipefail
build=${1:-build}
bench="$build/benchmarks/clothsim-bench"
[ -x "$bench" ] || { echo "legs_study: $bench not built" >&2; exit 2; }
run() {  # run VARIANT ARGS...: the rows of one bench run, prefixed with VARIANT
  local variant=$1
  shift
  "$bench" --scene s3-legs --engine clothsim --integrator xpbd --repeats 1 "$@" 2>/dev/null | tail -n +2 | sed "s/^/$variant,/"
}
echo "variant,$("$bench" --scene s3-legs --engine clothsim --integrator xpbd --substeps 1 --frames 2 --warmup 0 --repeats 1 2>/dev/null | head -1)"
subs=1,2,4,8,16,32
run baseline --substeps "$subs,74,148"
run friction=0 --substeps "$subs" --set friction=0
run thickness=1mm --substeps "$subs" --set thickness=0.001
run tethers=off --substeps "$subs" --set tethers=0
run damping=0 --substeps "$subs" --set linear_damping=0
run no-speed-clamp --substeps "$subs" --set max_speed=0
run no-ccd --substeps "$subs" --set continuous=0
run edges=on --substeps "$subs" --set edges=1
run passes --substeps 2,8 --iterations 1,2,4,8,16
run passes+friction=0 --substeps 2,8 --iterations 1,2,4,8,16 --set friction=0
run collision=off --substeps 1,2,8 --set collision=0
