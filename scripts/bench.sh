#!/usr/bin/env bash
# Benchmark: loading a 512x512x141 DICOM series beside a plain ITK series reader; ClearView's
# camera and hotspot frames beside VTK's GPU ray-caster (isosurface mode) on the same volumes,
# viewport and GL implementation, one after the other in one run.
#   bash scripts/bench.sh [BUILD_DIR]      (default build/release; figures and ratios printed,
#                                          JSON written to BUILD_DIR/bench-*.json)
# Without a display the VTK peer runs under Xvfb (VTK draws into an X window).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
[ -x "$build/bench/clearview-bench" ] || { cmake --preset release >/dev/null; cmake --build --preset release; }
"$build/bench/clearview-load-bench" "$build/bench-load.json" "$build/bench-series-512x512x141"
"$build/bench/clearview-bench" "$build/bench-clearview.json"
if [ -x "$build/bench/vtk-peer" ]; then
    if [ -n "${DISPLAY:-}" ]; then "$build/bench/vtk-peer" "$build/bench-vtk.json"
    else xvfb-run -a -s "-screen 0 1920x1280x24" "$build/bench/vtk-peer" "$build/bench-vtk.json"; fi
    python3 - "$build/bench-clearview.json" "$build/bench-vtk.json" <<'PY'
import json, sys
ours = json.load(open(sys.argv[1]))["frames"]
vtk = {(f["volume"], f["width"], f["isos"]): f["frame_ms"] for f in json.load(open(sys.argv[2]))["frames"]}
print(f"{'volume':10} {'size':>10} {'layers':>6} {'camera':>10} {'hotspot':>9} {'VTK 2-iso':>10} {'cam/VTK':>8} {'hot/cam':>8}")
for f in ours:
    v = vtk.get((f["volume"], f["width"], 2))
    ratio = f"{f['camera_ms'] / v:8.3f}" if v else "       -"
    print(f"{f['volume']:10} {f['width']:>4}x{f['height']:<5} {f['layers']:>6} {f['camera_ms']:10.1f} "
          f"{f['hotspot_ms']:9.2f} {v or 0:10.1f} {ratio} {f['hotspot_ms'] / f['camera_ms']:8.3f}")
PY
fi
