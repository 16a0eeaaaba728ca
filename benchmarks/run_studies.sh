#!/bin/bash
# Runs every speed-against-accuracy study (docs/speed-accuracy.md) and draws the charts.
#   benchmarks/run_studies.sh [--quick|--full]
# --quick (default): small sizes, about 7 minutes on a 2-core machine; --full: the sizes
# the doc's conclusions should be checked at (hours). Builds the study programs if needed
# in $BUILD_DIR (default: build), with $JOBS parallel jobs (default 1). Writes CSV, the
# programs' printed tables (*.txt) and PNG charts into $OUT (default docs/speed-accuracy).
set -euo pipefail
size=--quick
case "${1:-}" in
  --quick|"") size=--quick ;;
  --full) size=--full ;;
  *) echo "usage: $0 [--quick|--full]" >&2; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT:-$root/docs/speed-accuracy}
studies=(study_timestep study_stability study_stiffness study_sleep study_neighbor)
mkdir -p "$out"
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release
fi
cmake --build "$build" --target "${studies[@]}" -j "${JOBS:-1}"
start=$SECONDS
for s in "${studies[@]}"; do
  t0=$SECONDS
  echo "== $s $size"
  "$build/benchmarks/$s" "$size" --out "$out" | tee "$out/${s#study_}.txt"
  echo "== $s: $((SECONDS - t0)) s"
done
# The paired studies (issue 19): resumable, one file per pile under $out/paired/runs_600/;
# time step, stiffness, sleep, neighbour search and the analysis knobs (the last three ~95 CPU s
# per seed);
# --quick: 4 seeds (about 12 CPU minutes), --full: 12 seeds (the committed charts have 14).
t0=$SECONDS
paired_seeds=4
[ "$size" = --full ] && paired_seeds=12
BUILD_DIR=$build OUT=$out/paired "$root/benchmarks/run_paired.sh" "$paired_seeds" 600 | tee "$out/paired/run.txt"
echo "== paired studies: $((SECONDS - t0)) s"
echo "== all studies: $((SECONDS - start)) s"
py=/usr/bin/python3
[ -x "$py" ] || py=python3
"$py" "$root/scripts/paired_stats.py" "$out/paired" --markdown | tee "$out/paired/paired_600.txt"
"$py" "$root/scripts/plot_studies.py" "$out"
