#!/usr/bin/env bash
# One command per figure of the paper: builds the driver, pours and analyses the ensembles
# (examples/paper, CSV into out/paper/<case>/), draws the PNGs (scripts/plot_paper.py) and
# prints their paths.
#
#   scripts/paper.sh fig2|fig3|fig4|supp11|evolution [driver options...]
#   e.g. scripts/paper.sh fig2 --particles 6000 --realizations 1000    (the paper's size)
#
# Options after the figure go to the driver (build/examples/paper/paper <fig> --help).
# OUT=dir changes the output folder, BUILD=dir the build folder.
set -euo pipefail
cd "$(dirname "$0")/.."
fig=${1:?usage: scripts/paper.sh fig2|fig3|fig4|supp11|evolution [options]}
shift
out=${OUT:-out/paper}
build=${BUILD:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$build" -j"$(nproc)" --target paper > /dev/null
"$build/examples/paper/paper" "$fig" --out "$out" "$@"
echo "pictures:"
/usr/bin/python3 scripts/plot_paper.py "$fig" "$out"
