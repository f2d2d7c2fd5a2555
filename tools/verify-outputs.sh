#!/usr/bin/env bash
# Checks a fresh run's output files with third-party readers: the Python `mcap` reader (every
# channel's schema and message count) and the Rerun command line (`rerun rrd verify`), both
# from PyPI, installed into a cached virtual environment.
#
#   tools/verify-outputs.sh [OUT_DIR]
#
# The environment lives in ${CAGEWEAR_VERIFY_VENV:-~/.cache/cagewear/verify-venv}, made once.
# The run is a short wear run of the reference scenario (two epochs of 16 shaft revolutions)
# and a short fast-loop run, written to OUT_DIR (default: a new temporary directory).
set -euo pipefail
cd "$(dirname "$0")/.."

source tools/verify-venv.sh

OUT="${1:-$(mktemp -d -t cagewear-verify-XXXXXX)}"
mkdir -p "$OUT"
short=(--set run.revolutions=16 --set run.transient_revolutions=4 --set cosim.max_epochs=2 --quiet)
rm -rf "$OUT/run" "$OUT/dynamics"
cargo run --release --quiet -- run scenarios/reference.toml --out "$OUT/run" "${short[@]}" >/dev/null
cargo run --release --quiet -- dynamics scenarios/reference.toml --out "$OUT/dynamics" \
    --revolutions 12 --set run.transient_revolutions=4 --quiet >/dev/null

for dir in "$OUT/run" "$OUT/dynamics"; do
    "$VENV/bin/python" tools/verify_mcap.py "$dir"
    "$VENV/bin/rerun" rrd verify "$dir/run.rrd"
    for plot in "$dir"/plots/*.png "$dir"/plots/*/*.png; do
        [ -e "$plot" ] || continue
        head -c 8 "$plot" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" \
            || { echo "verify-outputs: $plot is not a PNG file"; exit 1; }
    done
    echo "verify-outputs: $dir: $(ls "$dir"/plots/*.png "$dir"/plots/*/*.png 2>/dev/null | wc -l) plots"
done
echo "verify-outputs: all files parse ($OUT)"
