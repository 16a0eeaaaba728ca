#!/bin/bash
# The paired studies of docs/speed-accuracy.md (issue 19), resumable: every finished pile is
# one file under $OUT/runs_<N>/ and is skipped when present, so rerunning continues where a
# previous run stopped. Seeds are added one at a time over all settings, so whenever it stops
# every finished seed is a complete set of pairs.
#   benchmarks/run_paired.sh [SEEDS] [PARTICLES]      (defaults 24 seeds, 600 grains)
#   STUDIES="sleep neighbor" benchmarks/run_paired.sh 14   (a subset; default: all eight)
# At the end it forms the statistics (scripts/paired_stats.py $OUT --markdown, into
# $OUT/paired_<N>.txt) and the stiffness chooser's table from them (study_stiffness --paired,
# into $OUT/../stiffness_choice.csv); the charts: scripts/plot_studies.py.
set -euo pipefail
seeds=${1:-24}
particles=${2:-600}
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
out=${OUT:-$root/docs/speed-accuracy/paired}
[ -f "$build/CMakeCache.txt" ] || cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DGRAINLINE_BUILD_BENCHMARKS=ON
cmake --build "$build" --target study_paired study_stiffness -j "${JOBS:-1}"
prog=$build/benchmarks/study_paired
mkdir -p "$out"
start=$SECONDS
[ -f "$out/contact.csv" ] || "$prog" --study contact --out "$out"
for s in $(seq 1 "$seeds"); do
  for study in ${STUDIES:-timestep stiffness hertz hertz_guard sleep neighbor analysis walks}; do
    "$prog" --study "$study" --seeds "$s" --particles "$particles" --out "$out" 2>/dev/null
  done
  echo "== seed $s done, $((SECONDS - start)) s"
done
py=/usr/bin/python3
[ -x "$py" ] || py=python3
rel=$(realpath --relative-to="$root" "$out")  # so that the printed tables name no machine's paths
(cd "$root" && "$py" scripts/paired_stats.py "$rel" --particles "$particles" --markdown > "$rel/paired_$particles.txt")
if [ -f "$out/stiffness_deviation.csv" ]; then
  "$build/benchmarks/study_stiffness" --paired "$out/stiffness_deviation.csv" --out "$out/.."
fi
