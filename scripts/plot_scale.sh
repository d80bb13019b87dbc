#!/usr/bin/env bash
# Scaling with the patch count: runs `metrolux bench scale` once per patch count (one process
# each, so that each peak RSS is that size's own), gathers the rows into RESULTS.json and plots
# two panels into OUT.png: bytes per patch (accounted by memory_footprint and peak RSS) and CPU
# time per ray (solver and the raw caster) against patches (log x). Needs jq and gnuplot
# (scripts/setup.sh installs both).
# Usage: scripts/plot_scale.sh METROLUX RESULTS.json OUT.png [SCENE [PATCHES [RAYS]]]
#   defaults: SCENE cornell, PATCHES 100000,300000,1000000,3000000,10000000, RAYS 1000000
set -euo pipefail
if (($# < 3 || $# > 6)); then
  echo "usage: $0 METROLUX RESULTS.json OUT.png [SCENE [PATCHES [RAYS]]]" >&2
  exit 2
fi
bin=$1 json=$2 png=$3 scene=${4:-cornell} patches=${5:-100000,300000,1000000,3000000,10000000} rays=${6:-1000000}
[[ -x $bin ]] || { echo "$0: $bin: not an executable (build/release/metrolux?)" >&2; exit 1; }
command -v jq >/dev/null || { echo "$0: jq is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "$0: gnuplot is not installed (scripts/setup.sh installs it)" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
IFS=, read -ra counts <<< "$patches"
for n in "${counts[@]}"; do
  "$bin" bench scale "$scene" --patches "$n" --rays "$rays" --json -q > "$tmp/$n.json"
done
jq -s --arg scene "$scene" '{bench: "scale", scene: $scene, rows: [.[].rows[]] | sort_by(.patches)}' "$tmp"/*.json > "$json"
jq -r '.rows[] | "\(.patches) \(.bytes_per_patch) \(.peak_rss_bytes_per_patch) \(.solver_cpu_us_per_ray) \(.raw_cpu_us_per_ray) \(.world_bytes_per_patch) \(.tessellation_cpu_seconds) \(.peak_rss_bytes_after_world / .patches)"' \
  "$json" > "$tmp/scale.dat"
{
  echo "set terminal pngcairo size 1000,380 font 'sans,10'"
  echo "set output '$png'"
  echo "set multiplot layout 1,2 title 'metrolux bench scale ($scene, $rays rays per solve)'"
  echo "set logscale x; set grid; set key top left; set xlabel 'patches'"
  echo "set title 'memory'; set ylabel 'bytes per patch'; set yrange [0:*]"
  echo "plot '$tmp/scale.dat' using 1:3 with linespoints lw 2 pt 7 title 'peak RSS', \\"
  echo "     '' using 1:2 with linespoints lw 2 pt 5 title 'accounted (info, stats)', \\"
  echo "     '' using 1:8 with linespoints lw 2 pt 11 title 'peak RSS while building the world', \\"
  echo "     '' using 1:6 with linespoints lw 2 pt 9 title 'world (mesh, BVH, patch tables)', \\"
  echo "     200 with lines dt 2 lc rgb 'black' title '200 B target'"
  echo "set title 'time per ray'; set ylabel 'CPU µs per ray'; set logscale y; set yrange [*:*]"
  echo "plot '$tmp/scale.dat' using 1:4 with linespoints lw 2 pt 7 title 'solver (metropolis)', \\"
  echo "     '' using 1:5 with linespoints lw 2 pt 5 title 'raw caster (limit)'"
  echo "unset multiplot"
} > "$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
echo "wrote $json and $png (${#counts[@]} patch counts)"
