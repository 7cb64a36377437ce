#!/usr/bin/env bash
# 16 characters of the character scene stepped as a crowd on 1 and 2 threads, three bench runs
# of five alternating repeats each (address-space randomisation off); each run's rows, then its
# speed-up line (the crowd's, and a trivially parallel arithmetic loop's timed between the same
# repeats). Usage: BENCH=build/benchmarks/clothsim-bench 2026-12-17c-crowd-run.sh > out.txt
set -euo pipefail
for run in 1 2 3; do
  echo "# run $run: setarch x86_64 -R $BENCH --crowd 16 --threads 2 --repeats 5 --frames 150 --warmup 30"
  setarch x86_64 -R "$BENCH" --crowd 16 --threads 2 --repeats 5 --frames 150 --warmup 30 2>&1
done
