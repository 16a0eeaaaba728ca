#!/usr/bin/env bash
# The confirmatory study's results from the committed summaries alone, in about a minute
# (docs/confirmatory.md, docs/data/confirmatory/README.md):
#   OUT/tables.md   the registered analysis (F1-F6: statistic, SE, Z, p, Holm step, verdict),
#                   then the secondary measures and each protocol's cost (they decide nothing)
#   OUT/*.png       the figures (scripts/plot_confirmatory.py)
#
#   scripts/confirmatory_report.sh                          OUT = docs/confirmatory-figures
#   scripts/confirmatory_report.sh --data DIR --test-data --out DIR     (test pours)
#
# Like its three scripts it refuses the study's folders until every protocol has its
# registered n (no interim looks), and writes nothing then. Debian's /usr/bin/python3 with
# python3-matplotlib (PYTHON=... for another).
set -euo pipefail
cd "$(dirname "$0")/.."
py=${PYTHON:-/usr/bin/python3}
data=docs/data/confirmatory out="" test=()
while [ $# -gt 0 ]; do
  case "$1" in
    --data) data=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --test-data) test=(--test-data); shift ;;
    *) echo "confirmatory_report.sh: unknown argument '$1' (--data DIR, --out DIR, --test-data)" >&2; exit 2 ;;
  esac
done
if [ -z "$out" ]; then
  [ ${#test[@]} -eq 0 ] || { echo "confirmatory_report.sh: --test-data needs its own --out" >&2; exit 2; }
  out=docs/confirmatory-figures
fi
# All three run before anything is written, so a refusal leaves no partial report.
primary=$("$py" scripts/confirmatory_analysis.py --data "$data" "${test[@]}" --markdown)
secondary=$("$py" scripts/confirmatory_secondary.py --data "$data" "${test[@]}" --markdown)
"$py" scripts/plot_confirmatory.py --data "$data" "${test[@]}" --out "$out"
{
  [ ${#test[@]} -eq 0 ] || echo "**TEST DATA (not the study)**"
  echo "## Primary findings (the registered analysis, docs/confirmatory.md)"
  echo
  echo "$primary"
  echo
  echo "## Secondary measures and cost (reported; they decide nothing)"
  echo
  echo "$secondary"
} > "$out/tables.md"
echo "$out/tables.md"
