#!/usr/bin/env bash
# Plots error against time from a `metrolux bench compare --json` file: one panel per scene,
# relMSE (log) against the wall time of each run (log), one line per method (metropolis,
# shooting, path), the equal-time rows only, and a dashed line at the reference's own noise
# (the floor every run's relMSE has, ratios[].reference_noise) where the file has it. Needs jq and gnuplot (scripts/setup.sh installs
# both). Usage: scripts/plot_error_time.sh RESULTS.json OUT.png
set -euo pipefail
if (($# != 2)); then
  echo "usage: $0 RESULTS.json OUT.png" >&2
  exit 2
fi
json=$1 png=$2
[[ -r $json ]] || { echo "$0: $json: cannot read the results file" >&2; exit 1; }
command -v jq >/dev/null || { echo "$0: jq is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
command -v gnuplot >/dev/null || { echo "$0: gnuplot is not installed (scripts/setup.sh installs it)" >&2; exit 1; }
jq -e '.rows | type == "array"' "$json" >/dev/null 2>&1 || { echo "$0: $json: not a bench compare JSON (no rows)" >&2; exit 1; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mapfile -t scenes < <(jq -r '[.rows[] | select(.budget_kind == "time") | .scene] | unique | .[]' "$json")
((${#scenes[@]})) || { echo "$0: $json: no equal-time rows" >&2; exit 1; }
methods=(metropolis shooting path)
for i in "${!scenes[@]}"; do
  for m in "${methods[@]}"; do
    jq -r --arg s "${scenes[$i]}" --arg m "$m" \
      '.rows[] | select(.budget_kind == "time" and .scene == $s and .method == $m) | "\(.budget) \(.seconds) \(.rel_mse)"' \
      "$json" | sort -g > "$tmp/$i.$m.dat"
  done
done

n=${#scenes[@]}
cols=$((n < 3 ? n : 3))
rows=$(((n + cols - 1) / cols))
{
  echo "set terminal pngcairo size $((430 * cols)),$((340 * rows)) font 'sans,10'"
  echo "set output '$png'"
  echo "set multiplot layout $rows,$cols title 'relMSE vs. wall time'"
  echo "set logscale xy; set grid; set key top right; set xlabel 'seconds'; set ylabel 'relMSE'"
  for i in "${!scenes[@]}"; do
    title=$(basename "${scenes[$i]}")
    echo "set title '${title//\'/}'"
    echo "plot '$tmp/$i.metropolis.dat' using 2:3 with linespoints lw 2 pt 7 title 'metropolis', \\"
    echo "     '$tmp/$i.shooting.dat' using 2:3 with linespoints lw 2 pt 5 title 'shooting', \\"
    noise=$(jq -r --arg s "${scenes[$i]}" \
      '[.ratios[]? | select(.scene == $s and .budget_kind == "time") | .reference_noise // 0] | max // 0' "$json")
    if [[ $noise != 0 && $noise != null ]]; then
      echo "     '$tmp/$i.path.dat' using 2:3 with linespoints lw 2 pt 9 title 'path', \\"
      echo "     $noise with lines dt 2 lc rgb 'gray40' title 'reference noise'"
    else
      echo "     '$tmp/$i.path.dat' using 2:3 with linespoints lw 2 pt 9 title 'path'"
    fi
  done
  echo "unset multiplot"
} > "$tmp/plot.gp"
gnuplot "$tmp/plot.gp"
echo "wrote $png (${#scenes[@]} scenes)"
