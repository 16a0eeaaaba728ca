#!/bin/bash
# ctest (examples/CMakeLists.txt): a quickstart ensemble with --store killed by SIGKILL
# after its second pile is written, then rerun: the rerun pours only the piles the killed
# run had not finished, and the merged ensemble is byte-identical to one uninterrupted run.
# usage: check_killed_run.sh <quickstart> <scratch folder>
set -euo pipefail
qs=$1
out=$2
rm -rf "$out"
mkdir -p "$out"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
args=(--particles 120 --threads 1 --seed 5 --realizations 8)
"$qs" "${args[@]}" --out "$out/whole" > "$out/whole.log" 2>&1
"$qs" "${args[@]}" --out "$out/killed" --store "$out/store" > "$out/killed.log" 2>&1 &
pid=$!
stored() { find "$out/store" -name 'r*.grle' 2> /dev/null | wc -l; }
for _ in $(seq 1200); do
  [ "$(stored)" -ge 2 ] && break
  sleep 0.05
done
kill -KILL "$pid"
wait "$pid" 2> /dev/null || true
n=$(stored)
if [ "$n" -lt 2 ] || [ "$n" -ge 8 ]; then
  echo "the killed run had written $n of 8 piles when it was killed: nothing to resume, nothing tested" >&2
  exit 1
fi
"$qs" "${args[@]}" --out "$out/rerun" --store "$out/store" > "$out/rerun.log" 2>&1
if ! grep -q "$((8 - n)) poured, $n read" "$out/rerun.log"; then
  echo "the rerun after a kill at $n of 8 piles should pour $((8 - n)) and read $n:" >&2
  cat "$out/rerun.log" >&2
  exit 1
fi
cmp "$out/whole/ensemble.grle" "$out/rerun/ensemble.grle"
echo "killed at $n of 8 piles; the rerun poured $((8 - n)), read $n, and merged to the bits of one uninterrupted run"
