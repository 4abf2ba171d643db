#!/usr/bin/env bash
# First-image budget (docs/TESTING.md, Benchmarks): clearview-render --out x.png beside --info alone, phase
# by phase (read, fit, upload, brick maxima, program compilation, first frame, encode), on a first
# start (program and Mesa shader caches empty) and a second start of the same plan, for the
# bundled samples, a 512x512x141 and a 512x512x600 series written at benchmark time; and the
# window's launch to its first frame on screen (under Xvfb without a display). Prints the table
# and the ratios with "holds"/"MISSED"; JSON in BUILD_DIR/bench-first-image.json.
#   bash scripts/bench-first-image.sh [BUILD_DIR]      (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
if [ ! -x "$build/bench/clearview-first-image-bench" ]; then
    cmake --preset release >/dev/null
    cmake --build --preset release
fi
bench=("$build/bench/clearview-first-image-bench" "$build/bench-first-image.json" "$build")
if [ -n "${DISPLAY:-}" ]; then "${bench[@]}"
else xvfb-run -a -s "-screen 0 1920x1200x24" "${bench[@]}"; fi
