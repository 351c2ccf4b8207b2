#!/bin/sh
# Median `timings_ms.total` of `mantis perceive --repeat N --json` over every scene of a folder,
# organized against Euclidean segmentation at full resolution and every 4th pixel, in one run.
#
#   scripts/perceive_speed.sh FOLDER [REPEAT]
#
# FOLDER holds the .pcd scenes (the README's figures: the 45 of the mOSD learn set); REPEAT (runs
# per file, the median is kept) defaults to 50;
# MANTIS overrides the binary (default target/release/mantis, or $CARGO_TARGET_DIR's).
# Prints one line per configuration: the median over the files of their per-file medians, and
# the smallest and largest of those, milliseconds. The pipeline runs on one thread.
set -eu
folder=${1:?usage: scripts/perceive_speed.sh FOLDER [REPEAT] (FOLDER: .pcd scenes)}
repeat=${2:-50}
mantis=${MANTIS:-${CARGO_TARGET_DIR:-target}/release/mantis}
[ -x "$mantis" ] || { echo "error: $mantis is not an executable; build with cargo build --release or set MANTIS" >&2; exit 2; }
ls "$folder"/*.pcd >/dev/null 2>&1 || { echo "error: $folder: no .pcd files" >&2; exit 2; }
echo "machine: $(nproc) cores, $(uname -m); load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for subsample in 1 4; do
  for method in organized euclidean; do
    for file in "$folder"/*.pcd; do
      "$mantis" perceive "$file" --segmentation "$method" --subsample "$subsample" \
        --repeat "$repeat" --json |
        python3 -c 'import json, sys; print(json.load(sys.stdin)["timings_ms"]["total"])'
    done | sort -g | awk -v m="$method" -v s="$subsample" '
      { v[NR] = $1 }
      END {
        median = (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2
        printf "subsample %d, %-9s: median %.3f ms over %d files (per-file medians %.3f to %.3f)\n", s, m, median, NR, v[1], v[NR]
      }'
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
