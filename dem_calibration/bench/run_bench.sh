#!/bin/sh
# Benchmark of suffusion-dem against Debian's Yade 2023.02a, and speed against error.
# Usage: dem_calibration/bench/run_bench.sh [BIN_DIR] [OUT_DIR] [STAGES...]
#   stages: yade (side by side, 2,000 spheres; 10,000 timing), threads, error (speed vs error); default all.
set -e
BIN=${1:-build/bin}
OUT=${2:-dem_calibration/results/bench}
shift 2 2>/dev/null || true
if ! command -v yade >/dev/null 2>&1; then
  SUDO=$( [ "$(id -u)" = 0 ] || echo sudo )
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends yade
fi
exec /usr/bin/python3 "$(dirname "$0")/run_bench.py" --bin "$BIN" --out "$OUT" "$@"
