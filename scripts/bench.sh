#!/usr/bin/env bash
# Benchmark, in one run:
#  1. loading a 512x512x141 DICOM series beside a plain ITK series reader; ClearView's camera and
#     hotspot frames beside VTK's GPU ray-caster (isosurface mode) on the same volumes, viewport
#     and GL implementation (camera move 20x VTK's, hotspot move 200x cheaper; read <= 0.7x
#     ITK's, memory while loading <= 1.5x the volume);
#  2. the first image phase by phase, first and second start, the window's first frame, and the
#     first image beside VTK's on one MetaImage file (5x sooner) (scripts/bench-first-image.sh);
#  3. the window dragged and hovered, its 3D view 1400x900: frame times, resolution scale, the
#     full frame after the release (bench-window.sh);
#  4. segment preparation beside ITK's filters, ten segments beside one (bench-segments.sh);
#  5. exports at 2000x1500 and 4000x3000, a 512x512x3000 CT's memory (bench-exports.sh);
#  6. batches: studies per hour per core, locally and through Slurm (bench-batch.sh);
# then every target's verdict once more, together.
#   bash scripts/bench.sh [BUILD_DIR]      (default build/release; figures and ratios printed,
#                                          JSON written to BUILD_DIR/bench-*.json)
# Without a display the VTK peer and the window run under Xvfb.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
log=$(mktemp)
trap 'rm -f "$log"' EXIT

run_all() {
[ -x "$build/bench/clearview-bench" ] || { cmake --preset release >/dev/null; cmake --build --preset release; }
"$build/bench/clearview-load-bench" "$build/bench-load.json" "$build/bench-series-512x512x141"
"$build/bench/clearview-bench" "$build/bench-clearview.json"
if [ -x "$build/bench/vtk-peer" ]; then
    if [ -n "${DISPLAY:-}" ]; then "$build/bench/vtk-peer" "$build/bench-vtk.json"
    # -noreset: Xvfb must not reset between VTK windows (one closes, the next connects).
    else xvfb-run -a -s "-screen 0 1920x1280x24 -noreset" "$build/bench/vtk-peer" "$build/bench-vtk.json"; fi
    python3 - "$build/bench-clearview.json" "$build/bench-vtk.json" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
ours = report["frames"]
vtk = {(f["volume"], f["width"], f["isos"]): f["frame_ms"] for f in json.load(open(sys.argv[2]))["frames"]}
print(f"{'volume':10} {'size':>10} {'layers':>6} {'camera':>10} {'hotspot':>9} {'VTK 2-iso':>10} {'cam/VTK':>8} {'hot/cam':>8}")
for f in ours:
    v = vtk.get((f["volume"], f["width"], 2))
    ratio = f"{f['camera_ms'] / v:8.3f}" if v else "       -"
    print(f"{f['volume']:10} {f['width']:>4}x{f['height']:<5} {f['layers']:>6} {f['camera_ms']:10.1f} "
          f"{f['hotspot_ms']:9.2f} {v or 0:10.1f} {ratio} {f['hotspot_ms'] / f['camera_ms']:8.3f}")
# The frame targets, on the 512^3 CT at 800x600 with skin context + bone focus: a camera move 20x
# faster than VTK's two-iso frame, a hotspot move 200x cheaper than a camera move.
main = next(f for f in ours if f["volume"] == "512^3" and f["width"] == 800 and f["layers"] == 2)
peer = vtk.get(("512^3", 800, 2))
def verdict(ok): return "holds" if ok else "MISSED"
if peer:
    r = main["camera_ms"] / peer
    print(f"camera move / VTK two-iso frame: {r:.3f}, {1 / r:.1f}x faster (target <= 0.05): {verdict(r <= 0.05)}")
r = main["camera_ms"] / main["hotspot_ms"]
print(f"camera move / hotspot move: {r:.0f} (target >= 200): {verdict(r >= 200)}")
r = main["camera_ms"] / main["whole_composite_ms"]
print(f"  (a hotspot move re-composites the pixels its sphere covers; compositing every pixel: "
      f"{main['whole_composite_ms']:.2f} ms, 1/{r:.0f} of a camera move)")
a, b = report["compositing_512_ms"], report["compositing_64_ms"]
d = abs(a - b) / max(a, b)
print(f"compositing 512^3 {a:.2f} ms, 64^3 {b:.2f} ms: differ by {100 * d:.0f} % (target < 20 %): {verdict(d < 0.2)}")
PY
fi

for part in first-image window segments exports batch; do
    echo
    echo "== scripts/bench-$part.sh"
    bash "scripts/bench-$part.sh" "$build" || echo "bench-$part.sh failed: MISSED"
done
}
run_all 2>&1 | tee "$log" || echo "a benchmark stopped early: MISSED" | tee -a "$log"  # verdicts: this run

echo
echo "== targets of this run"
grep -E "holds|MISSED" "$log" | grep -v "^== " | sed 's/^ *//' | sort -u > "$log.verdicts" || true
held=$(grep -c "holds" "$log.verdicts" || true)
missed=$(grep -c "MISSED" "$log.verdicts" || true)
cat "$log.verdicts"
rm -f "$log.verdicts"
echo "$held targets hold, $missed missed"
