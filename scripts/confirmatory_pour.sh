#!/usr/bin/env bash
# One core's share of the confirmatory pours (docs/data/confirmatory/README.md): every
# protocol in the registration's order, P1-P4 then S1-S3, each over its half of the indices
# (piles k = 0-47 or 48-95, silos 0-15 or 16-31); summaries already there are skipped, so
# the same command resumes. Run one per core:
#
#   nohup scripts/confirmatory_pour.sh 0 14:55 > pour0.log 2>&1 &
#   nohup scripts/confirmatory_pour.sh 1 14:55 > pour1.log 2>&1 &
#
# HALF (0 or 1) and STOP (HH:MM UTC: no realization is started at or after it; a 6 000-grain
# pile takes up to ~8 minutes, a silo ~2). BIN=path picks the driver (default
# build/examples/confirmatory; the study's later protocols were poured with a build of
# 283d104, see the README's engine table), OUT= the summaries' root.
set -euo pipefail
half=${1:?usage: confirmatory_pour.sh HALF(0|1) STOP(HH:MM UTC)}
stop=${2:?usage: confirmatory_pour.sh HALF(0|1) STOP(HH:MM UTC)}
case "$half" in 0|1) ;; *) echo "confirmatory_pour.sh: HALF must be 0 or 1, got '$half'" >&2; exit 2 ;; esac
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${BIN:-$root/build/examples/confirmatory}
out=${OUT:-$root/docs/data/confirmatory}
[ -x "$bin" ] || { echo "confirmatory_pour.sh: no driver at $bin (cmake --build build --target confirmatory)" >&2; exit 2; }
for proto in P1 P2 P3 P4; do
  nice -n 10 "$bin" --protocol $proto --first $((half * 48)) --count 48 --stop-at "$stop" --out "$out"
done
for proto in S1 S2 S3; do
  nice -n 10 "$bin" --protocol $proto --first $((half * 16)) --count 16 --stop-at "$stop" --out "$out"
done
