#!/usr/bin/env bash
# The Solling case study of docs/sensitivity.md: Morris, Sobol and DGSM of the r3PG vignette's
# log-likelihood over its 54 ranged parameters and 6 error sigmas, and the Morris ranking beside
# the vignette's stored one. Reads the data from ../shared (or THREEPG_SHARED); writes the tables
# into OUT (default: a temporary folder) and the figures beside them.
#   docs/sensitivity/solling.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/../.."
SHARED="${THREEPG_SHARED:-$(cd .. && pwd)/shared}"
OUT="${1:-$(mktemp -d)}"
DATA="$SHARED/data/solling"
STAND="$SHARED/reference/solling_vignette_s1/inputs"
cargo build --release -q -p threepg-cli -p threepg-stand-sensitivity --examples --bins
T=target/release/threepg
COMMON=("$STAND" --factors "$DATA/param_solling.csv,$DATA/error_solling.csv" --allow-outside-defaults --observations "$DATA/observ_solling.csv" --seed 1)
time "$T" sensitivity morris "${COMMON[@]}" --objective loglik --trajectories 1000 --levels 20 --math fast \
  --output "$OUT/morris.csv" --plot "$OUT/morris.png" 2> "$OUT/morris.log"
time "$T" sensitivity morris "${COMMON[@]}" --objective loglik:each --trajectories 1000 --levels 20 --math fast \
  --output "$OUT/morris_terms.csv" 2> "$OUT/morris_terms.log"
time "$T" sensitivity sobol "${COMMON[@]}" --objective loglik --n 4096 --math fast \
  --output "$OUT/sobol.csv" --plot "$OUT/sobol.png" 2> "$OUT/sobol.log"
time "$T" sensitivity dgsm "${COMMON[@]}" --objective loglik --n 1000 \
  --output "$OUT/dgsm.csv" --plot "$OUT/dgsm.png" 2> "$OUT/dgsm.log"
# the vignette's own design: 500 trajectories, jumps of 3 grid steps (R's grid.jump = 3)
time "$T" sensitivity morris "${COMMON[@]}" --objective loglik --trajectories 500 --levels 20 --jump 3 --math fast \
  --output "$OUT/morris_vignette.csv" --plot "$OUT/morris_vignette.png" 2> "$OUT/morris_vignette.log"
# the three methods on one output, stem biomass at the end (2013-12), over the 54 parameters
OUTPUT=("$STAND" --factors "$DATA/param_solling.csv" --allow-outside-defaults --seed 1 --objective biom_stem@last --math fast)
time "$T" sensitivity morris "${OUTPUT[@]}" --trajectories 1000 --levels 20 \
  --output "$OUT/stem_morris.csv" --plot "$OUT/stem_morris.png" 2> "$OUT/stem_morris.log"
time "$T" sensitivity sobol "${OUTPUT[@]}" --n 4096 --output "$OUT/stem_sobol.csv" --plot "$OUT/stem_sobol.png" 2> "$OUT/stem_sobol.log"
time "$T" sensitivity dgsm "${OUTPUT[@]}" --n 1000 --output "$OUT/stem_dgsm.csv" --plot "$OUT/stem_dgsm.png" 2> "$OUT/stem_dgsm.log"
for m in morris morris_vignette; do
  echo "== $m"
  target/release/examples/vignette_ranking "$OUT/$m.csv" "$DATA/morris_r3pg.csv"
done | tee "$OUT/ranking.txt"
echo "results in $OUT"
