#!/usr/bin/env bash
# Installs what grainline needs (Debian, as root), builds, pours and analyses an ensemble
# of 2D narrow-source piles, and draws contact lines and base stress. Extra arguments go
# to the example (see build/examples/quickstart --help).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$(nproc)" --target quickstart
./build/examples/quickstart --out out/quickstart "$@"
echo "pictures:"
/usr/bin/python3 scripts/plot_quickstart.py out/quickstart
