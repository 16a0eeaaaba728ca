#!/usr/bin/env bash
# Cost against N (issue 17): particle-steps per second of a settled 3D box (the paper's
# physics, the box3d scene of the LAMMPS side-by-side: periodic in x and y, floor at z = 0)
# at about 1e3, 1e4, 1e5 and 1e6 spheres, one thread. The 1e3 box (8 x 8 x 16 lattice) and
# the 1e4 box (24 x 24 x 18) are dropped and settled (120 000 steps, 0.61 s) by
# bench_throughput; the larger ones are the settled 1e4 box repeated 3 x 3 and 10 x 10 in x
# and y (the same packing, larger; tangential histories start from zero), and 4 x 4 and
# 5 x 5 between them. Every box is sorted by cell at its first build (--sort-every 1), the
# order a long run keeps: the copies' own order is faster than any order a box settled
# whole can have (docs/performance.md, "Cost against N"). Each size is timed --repeats
# times, interleaved, and the best kept; with AB_PREFETCH=1 each run is paired with one with SimulationOptions::
# prefetch_from_particles out of reach (variant no-prefetch; the table and the chart show
# the default, the chart the other variant as its own line). With LAMMPS=1 LAMMPS times the
# same boxes too (variant lammps: benchmarks/lammps/in.box3d_settled from a data file of
# benchmarks/lammps/tile_box3d.py; LAMMPS sorts its atoms at the start of a run), so the
# chart shows what the machine does to a code that is not ours.
#   benchmarks/n_sweep.sh [BUILD] [REPEATS]       (default build, 3)
# Writes docs/performance/n_sweep_<date>.csv and prints its table; scripts/plot_n_sweep.py
# (which also prints the table, --table) charts it.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
repeats=${2:-3}
bench=$build/benchmarks/bench_throughput
[ -x "$bench" ] || { echo "n_sweep.sh: $bench not found: build the benchmarks" >&2; exit 2; }
work=${WORK:-$build/n-sweep}
mkdir -p "$work"
out=${OUT:-$root/docs/performance/n_sweep_$(date -u +%F).csv}
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
settle() {  # name nx ny nz
  [ -f "$work/$1_settled.dump" ] && return
  "$py" "$root/benchmarks/lammps/make_box3d.py" "$work/$1.data" "$2" "$3" "$4" 12345
  echo "settling $1 ($2 x $3 x $4) ..." >&2
  "$bench" --scene box3d --input "$work/$1.data" --steps 120000 --write-dump "$work/$1_settled.dump" > /dev/null
}
settle small 8 8 16
settle box 24 24 18
echo "date,load_1min,label,tile,particles,steps,seconds,particle_steps_per_s,rebuilds,contacts,repeat,variant" > "$out"
# label input tile steps (about 2e8 particle-steps each, at least 100 steps)
cases=("1e3 small 1 100000" "1e4 box 1 10000" "1e5 box 3 1200" "1.7e5 box 4 700" "2.6e5 box 5 450"
       "1e6 box 10 120")
variants=(default)
[ "${AB_PREFETCH:-0}" = 1 ] && variants+=(no-prefetch)
if [ "${LAMMPS:-0}" = 1 ]; then
  command -v lmp > /dev/null || { echo "n_sweep.sh: LAMMPS=1 but no lmp (GRAINLINE_WITH_LAMMPS=1 scripts/install-deps.sh)" >&2; exit 2; }
  variants+=(lammps)
fi
lammps_time() {  # name tile steps -> "particles steps seconds particle-steps/s" of the timed run
  local data="$work/$1_t$2.data"
  [ -f "$data" ] || "$py" "$root/benchmarks/lammps/tile_box3d.py" "$work/$1_settled.dump" "$2" "$data"
  (cd "$work" && lmp -in "$root/benchmarks/lammps/in.box3d_settled" -var data "$data" -var steps "$3" \
     -log "$work/log.$1_t$2" -screen none > /dev/null)
  # (the side-by-side's reader of the log's "Loop time" lines)
  "$py" -c "import sys; sys.path.insert(0, '$root/benchmarks')
from lammps_side_by_side import lammps_loop_times
loops = lammps_loop_times('$work/log.$1_t$2') or sys.exit('n_sweep.sh: no Loop time in $work/log.$1_t$2')
t, s, n = loops[-1]
print(n, s, t, f'{n * s / t:.4e}')"
}
for r in $(seq 1 "$repeats"); do
  for c in "${cases[@]}"; do
    set -- $c
    for v in "${variants[@]}"; do
      if [ "$v" = lammps ]; then
        read -r n steps secs ps <<< "$(lammps_time "$2" "$3" "$4")"
        rebuilds= contacts=
      else
        extra=()
        [ "$v" = no-prefetch ] && extra=(--prefetch-from 1000000000000)
        line=$("$bench" --scene box3d --input "$work/$2_settled.dump" --tile "$3" --steps "$4" --sort-every 1 "${extra[@]}")
        IFS=, read -r _ _ _ n steps secs ps rebuilds contacts _ _ <<< "$line"
      fi
      echo "$(date -u +%FT%H:%M),$(cut -d' ' -f1 /proc/loadavg),$1,$3,$n,$steps,$secs,$ps,$rebuilds,$contacts,$r,$v" >> "$out"
      echo "N=$n $v: $ps particle-steps/s (repeat $r)" >&2
    done
  done
done
"$py" "$root/scripts/plot_n_sweep.py" --table "$out"
