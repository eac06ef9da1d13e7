#!/usr/bin/env bash
# The figure of docs/grid.md: the built-in demo grid (every 8th row and column of the synthetic
# Swiss-like grid, 20 illustrative draws) and its map.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo run --release -q -p threepg-cli -- grid --example --map docs/grid/demo_map.png -o /tmp/demo_grid.csv
