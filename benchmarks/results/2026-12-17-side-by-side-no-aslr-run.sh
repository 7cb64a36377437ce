#!/bin/bash
# Every clothsim-bench clothsim row, 8943733 (old) against HEAD (head), alternating builds on core 1,
# three rounds, address-space randomisation off (setarch -R) so that both builds run with one layout.
cd /tmp/sbs4
for r in 1 2 3; do
  for w in old head; do
    if [[ $w == old ]]; then b=/tmp/b-old/benchmarks/clothsim-bench; else b=/tmp/b-head/clothsim-bench; fi
    setarch x86_64 -R taskset -c 1 $b --engine clothsim --repeats 1 --frames 100 --warmup 20 > $w-$r.csv 2> $w-$r.err
  done
done
echo done > finished
