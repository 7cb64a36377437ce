#!/bin/bash
# 8943733 against HEAD, interleaved per scene (old, new) in three rounds, one pinned core.
cd /tmp/sbs3
for r in 1 2 3; do
  for s in character s1-flag-32 s1-flag-64 s1-flag-128 s2-drape s3-legs; do
    taskset -c 1 /tmp/b-old/benchmarks/clothsim-bench --engine clothsim --scene $s --repeats 1 --frames 100 --warmup 20 > old-$r-$s.csv 2>/dev/null
    taskset -c 1 /tmp/bench-head --engine clothsim --scene $s --repeats 1 --frames 100 --warmup 20 > new-$r-$s.csv 2>/dev/null
  done
done
echo done > finished
