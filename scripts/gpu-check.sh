#!/usr/bin/env bash
# The GPU checks of threepg-gpu (issue 17), for a machine with an NVIDIA GPU, the CUDA driver and
# NVRTC 12: the CUDA tests (every r3PG reference case on the GPU within 1e-9 of the CPU's exact
# path, THREEPG_REQUIRE_CUDA=1 so that a missing GPU fails) and the benchmark of 10^5 and 10^6
# Solling runs on every engine side by side. Results go to RESULTS_DIR (default: $OUT, else
# ./gpu-check-results): nvidia-smi.txt, cuda-tests.txt, bench-1e5.md, bench-1e6.md, and
# grid.txt: the synthetic Swiss grid (18,745 cells x 500 draws, 336 months) on the GPU, and a
# slice of it on the GPU and the CPU compared.
#
#   scripts/gpu-check.sh --prepare     # on a build machine: the test and bench binaries and the
#                                      # reference cases' inputs into target/gpu-check (for a GPU
#                                      # machine without network access; nothing of it is committed)
#   scripts/gpu-check.sh [RESULTS_DIR] # on the GPU machine: uses target/gpu-check if prepared,
#                                      # else builds with cargo
#
# Runs in well under 10 minutes on one H100 (most of it NVRTC compiling 23 kernels).
set -euo pipefail
cd "$(dirname "$0")/.."
pack=target/gpu-check

if [ "${1:-}" = "--prepare" ]; then
  shared="${THREEPG_SHARED:-$(cd .. && pwd)/shared}"
  [ -d "$shared/reference" ] || { echo "error: no reference data at $shared (set THREEPG_SHARED)" >&2; exit 1; }
  tests=$(cargo test --release --locked -p threepg-gpu --test cuda --no-run --message-format=json 2>/dev/null |
    python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["name"] == "cuda":
        print(m["executable"])')
  cargo build --release --locked -p threepg-cli --bin bench_gpu --bin threepg
  rm -rf "$pack"
  mkdir -p "$pack/shared/reference"
  cp "$tests" "$pack/cuda-tests"
  cp target/release/bench_gpu target/release/threepg "$pack/"
  for case in "$shared"/reference/*/; do
    name=$(basename "$case")
    [ -f "$case/case.json" ] || continue
    mkdir -p "$pack/shared/reference/$name"
    cp -r "$case/case.json" "$case/inputs" "$case/resolved" "$pack/shared/reference/$name/"
  done
  du -sh "$pack"
  exit 0
fi

results="${1:-${OUT:-gpu-check-results}}"
mkdir -p "$results"
if [ -x "$pack/cuda-tests" ]; then
  tests="$pack/cuda-tests"
  bench="$pack/bench_gpu"
  threepg="$pack/threepg"
  export THREEPG_SHARED="$PWD/$pack/shared"
else
  export THREEPG_SHARED="${THREEPG_SHARED:-$(cd .. && pwd)/shared}"
  cargo build --release --locked -p threepg-cli --bin bench_gpu
  cargo test --release --locked -p threepg-gpu --test cuda --no-run
  cargo build --release --locked -p threepg-cli --bin threepg
  tests=""
  bench=target/release/bench_gpu
  threepg=target/release/threepg
fi
start=$(date +%s)
{ nvidia-smi || echo "nvidia-smi failed"; } > "$results/nvidia-smi.txt" 2>&1
export THREEPG_REQUIRE_CUDA=1 THREEPG_REQUIRE_SHARED=1
# every step runs (a failing test leaves the benchmarks to measure); the status says whether all passed
status=0
if [ -n "$tests" ]; then
  "$tests" --test-threads 1 --nocapture 2>&1 | tee "$results/cuda-tests.txt" || status=1
else
  cargo test --release --locked -p threepg-gpu --test cuda -- --test-threads 1 --nocapture 2>&1 | tee "$results/cuda-tests.txt" || status=1
fi
"$bench" 100000 2>&1 | grep -v '^warning' | tee "$results/bench-1e5.md" || status=1
"$bench" 1000000 --no-cpu-kernel 2>&1 | grep -v '^warning' | tee "$results/bench-1e6.md" || status=1
# the synthetic Swiss grid: all of it on the GPU, then a slice on the GPU and the CPU compared
grid() {
  local t0
  t0=$(date +%s.%N)
  timeout 240 "$threepg" grid --example --full --example-draws 500 "$@" 2>&1 | tail -1
  echo "  ($*: $(python3 -c "import time; print(round(time.time() - $t0, 2))") s wall)"
}
{
  grid --device cuda -o "$results/grid-cuda.csv" || echo "grid on the GPU failed or timed out"
  grid --cells 30000:32000 --math fast -o "$results/grid-cpu-part.csv" || true
  grid --cells 30000:32000 --device cuda -o "$results/grid-cuda-part.csv" || true
  python3 - "$results/grid-cpu-part.csv" "$results/grid-cuda-part.csv" <<'PY' || true
import csv, sys
a, b = (list(csv.reader(open(p))) for p in sys.argv[1:3])
worst = 0.0
for ra, rb in zip(a[1:], b[1:]):
    for x, y in zip(ra[7:], rb[7:]):
        x, y = float(x), float(y)
        if x != y:
            worst = max(worst, abs(x - y) / max(abs(x), abs(y)))
print(f"grid slice: {len(a) - 1} rows on the CPU, {len(b) - 1} on the GPU; largest relative difference {worst:.2e}")
PY
} 2>&1 | tee "$results/grid.txt"
rm -f "$results"/grid-*.csv
echo "gpu-check: $(( $(date +%s) - start )) s, status $status; results in $results"
exit $status
