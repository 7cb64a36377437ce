#!/usr/bin/env bash
# Speed / accuracy trade of every integrator and setting (the Pareto front), from clothsim-bench's
# CSV: an error column against time per frame, log-log. Rows that blew up (nan) are left out.
#   benchmarks/plot_pareto.sh results.csv SCENE out.png [rms_error_m|peak_strain|max_strain]
# The default metric is rms_error_m (against the converged reference); contact scenes such as
# s3-legs are judged by peak_strain (the worst frame's worst structural edge).
set -euo pipefail
csv=$1 scene=$2 out=$3 metric=${4:-rms_error_m}
case $metric in
  rms_error_m) column=16 label='RMS position error against XPBD-64 (m)' ;;
  peak_strain) column=12 label='peak strain, worst frame (|l/l0 - 1|)' ;;
  max_strain) column=11 label='max strain at the last frame (|l/l0 - 1|)' ;;
  *) echo "plot_pareto: unknown metric $metric (rms_error_m, peak_strain, max_strain)" >&2; exit 2 ;;
esac
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# One data file per integrator: us_per_frame_median, rms_error_m, "substeps x iterations".
awk -F, -v scene="$scene" -v dir="$tmp" -v c="$column" 'NR > 1 && $1 == "clothsim" && $2 == scene && $c != "" && $c != "nan" && $c > 0 {
  print $10, $c, $4 "x" $5 > (dir "/" $3 ".dat") }' "$csv"
plots="" colour=0
for f in "$tmp"/*.dat; do
  [ -e "$f" ] || continue
  name=$(basename "$f" .dat)
  sort -g -o "$f" "$f"  # the line runs from the fastest setting to the slowest
  colour=$((colour + 1))
  plots="$plots${plots:+, }'$f' using 1:2 with linespoints linecolor $colour pointtype 7 title '$name', '' using 1:2:3 with labels offset 0.7,0.7 font ',7' notitle"
done
[ -n "$plots" ] || { echo "plot_pareto: no clothsim rows for scene $scene in $csv" >&2; exit 2; }
gnuplot <<GNUPLOT
set terminal pngcairo size 900,600 font ',10'
set output '$out'
set logscale xy
set grid
set key outside right
set xlabel 'time per frame, median (us)'
set ylabel '$label'
set title 'clothsim on $scene: speed against accuracy (labels: substeps x iterations)'
plot $plots
GNUPLOT
