#!/usr/bin/env bash
# The Solling case study of docs/calibration.md: the r3PG vignette's 20 calibrated parameters and
# 6 error sigmas against observ_solling.csv, from the centre of the prior box, with each method.
# Reads the data from ../shared (or THREEPG_SHARED); writes into OUT (default: a temporary folder).
#   docs/calibration/solling.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/../.."
SHARED="${THREEPG_SHARED:-$(cd .. && pwd)/shared}"
OUT="${1:-$(mktemp -d)}"
DATA="$SHARED/data/solling"
STAND="$SHARED/reference/solling_vignette_s1/inputs"
cargo build --release -q -p threepg-cli
T=target/release/threepg
# the vignette's error table has min 0 for every sigma, where the likelihood is not finite:
# the same table with min 0.01
sed 's/,0,\([0-9.]*\)$/,0.01,\1/' "$DATA/error_solling.csv" > "$OUT/error_positive.csv"
PARAMETERS=nWS,aWS,nHB,nHC,Tmin,fN0,aH,fNn,rhoMax,pRn,rAge,Tmax,thinPower,alphaCx,Topt,gammaN1,rhoMin,mS,MaxAge,pFS20
SIGMAS=err_basal_area,err_dbh,err_height,err_biom_stem,err_biom_root,err_biom_foliage
COMMON=("$STAND" --observations "$DATA/observ_solling.csv" --ignore-outside
  --priors "$DATA/param_solling.csv,$OUT/error_positive.csv" --allow-outside-defaults
  --parameters "$PARAMETERS,$SIGMAS" --seed 1)
time "$T" calibrate "${COMMON[@]}" --method lbfgs -o "$OUT/lbfgs" > "$OUT/lbfgs.log" 2>&1
time "$T" calibrate "${COMMON[@]}" --method lbfgs --starts 8 -o "$OUT/lbfgs8" > "$OUT/lbfgs8.log" 2>&1
time "$T" calibrate "${COMMON[@]}" --method adam --learning-rate 0.01 --iterations 5000 -o "$OUT/adam" > "$OUT/adam.log" 2>&1
# (about 20 minutes on 2 cores with the low-rank mass matrix, 35 with the diagonal one: see
# docs/calibration.md)
time "$T" calibrate "${COMMON[@]}" --method nuts --chains 4 --tune 1000 --draws 1000 --mass-matrix low-rank \
  -o "$OUT/nuts" > "$OUT/nuts.log" 2>&1
time "$T" calibrate "${COMMON[@]}" --method dezs --chains 64 --iterations 20000 --math fast \
  --checkpoint "$OUT/dezs.ckpt" --plot "$OUT/dezs_trace.png" -o "$OUT/dezs" > "$OUT/dezs.log" 2>&1
time "$T" predict "$STAND" --draws "$OUT/dezs/posterior.zarr" --observations "$DATA/observ_solling.csv" \
  --plot "$OUT/bands.png" -o "$OUT/bands.csv" > "$OUT/predict.log" 2>&1
echo "results in $OUT"
