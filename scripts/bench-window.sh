#!/usr/bin/env bash
# Window benchmark (docs/TESTING.md, Benchmarks): the main window with its 3D view 1400x900,
# dragged (the camera orbits) and hovered (the hotspot follows the mouse) as a user does, on the
# 512^3 CT and the abdomen sample: frame-time percentiles, the resolution scale the drag was drawn
# at, the time to the full-resolution frame after the release. Prints the tables and the targets
# with "holds"/"MISSED"; JSON in BUILD_DIR/bench-window.json. Without a display it runs under Xvfb.
#   bash scripts/bench-window.sh [BUILD_DIR]      (default build/release)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
if [ ! -x "$build/bench/clearview-window-bench" ]; then
    cmake --preset release >/dev/null
    cmake --build --preset release --target clearview-window-bench
fi
bench=("$build/bench/clearview-window-bench" "$build/bench-window.json")
# The window with its docks around a 1400x900 view is about 2110x1460: a screen that holds it.
if [ -n "${DISPLAY:-}" ]; then "${bench[@]}"
else xvfb-run -a -s "-screen 0 2560x1600x24" "${bench[@]}"; fi
