#!/usr/bin/env bash
# Benchmark: segment preparation. Per segment of the abdomen sample's Organs preset, our
# smoothed indicator and signed distance field beside ITK's DiscreteGaussianImageFilter and
# SignedMaurerDistanceMapImageFilter on the same crop, in one run, both on every core; the STL
# surface of each. Then ten segments of a 512x512x600 label map (made at benchmark time) beside
# the one of them with the most voxels, prepared alone.
#   bash scripts/bench-segments.sh [BUILD_DIR] [--from-json]
#     (default build/release; JSON written to BUILD_DIR/bench-segments.json; --from-json prints
#      the table of an earlier run without running it again)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
json="$build/bench-segments.json"
if [ "${2:-}" != "--from-json" ]; then
    [ -x "$build/bench/clearview-segment-bench" ] ||
        cmake --build "$build" --target clearview-segment-bench
    "$build/bench/clearview-segment-bench" "$json"
fi
python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
def verdict(ok): return "holds" if ok else "MISSED"
print(f"segment preparation, {r['threads']} threads (ours and ITK), abdomen sample "
      f"{'x'.join(map(str, r['abdomen_grid']))}; one pass for all labels' boxes: "
      f"{r['abdomen_extents_ms']:.1f} ms")
print(f"{'segment':14} {'voxels':>8} {'smooth':>8} {'ITK':>8} {'ratio':>6} {'distance':>9} {'ITK':>8} "
      f"{'ratio':>6} {'STL ms':>7} {'triangles':>9}")
rows = r["abdomen"] + ([dict(r["large_compare"], segment="liver 512^2x600")] if "large_compare" in r else [])
worst_s = worst_d = 0
tot = [0, 0, 0, 0]
for s in rows:
    rs, rd = s["smooth_ms"] / s["itk_smooth_ms"], s["distance_ms"] / s["itk_distance_ms"]
    worst_s, worst_d = max(worst_s, rs), max(worst_d, rd)
    for i, k in enumerate(["smooth_ms", "itk_smooth_ms", "distance_ms", "itk_distance_ms"]):
        tot[i] += s[k]
    print(f"{s['segment'][:14]:14} {s['voxels']:>8} {s['smooth_ms']:8.1f} {s['itk_smooth_ms']:8.1f} {rs:6.2f} "
          f"{s['distance_ms']:9.1f} {s['itk_distance_ms']:8.1f} {rd:6.2f} {s['stl_ms']:7.1f} {s['stl_triangles']:>9}")
print(f"{'all':14} {'':>8} {tot[0]:8.1f} {tot[1]:8.1f} {tot[0] / tot[1]:6.2f} {tot[2]:9.1f} {tot[3]:8.1f} "
      f"{tot[2] / tot[3]:6.2f}")
print(f"smoothing / ITK DiscreteGaussian, all segments: {tot[0] / tot[1]:.2f}, worst segment {worst_s:.2f} "
      f"(target <= 1): {verdict(tot[0] <= tot[1])}")
print(f"distance / ITK SignedMaurer, all segments: {tot[2] / tot[3]:.2f}, worst segment {worst_d:.2f} "
      f"(target <= 1): {verdict(tot[2] <= tot[3])}")
print(f"512x512x600 map ({r['large_made_ms'] / 1000:.1f} s to make); one pass for all labels' boxes: "
      f"{r['large_extents_ms']:.0f} ms")
for st in r["large_sets"]:
    total = sum(s["smooth_ms"] + s["distance_ms"] for s in st["segments"])
    print(f"  ten {st['set']}: " + ", ".join(f"{s['segment']} {(s['smooth_ms'] + s['distance_ms']) / 1000:.1f}"
                                           for s in st["segments"]) + " s")
    ratio = st["ten_ms"] / st["one_ms"]
    print(f"  10 segments ({st['set']}) / 1 ({st['one']}, the most voxels, alone with its own pass): "
          f"{st['ten_ms'] / 1000:.1f} s / {st['one_ms'] / 1000:.1f} s = {ratio:.2f} (target <= 2): "
          f"{verdict(ratio <= 2)}")
    # Each field is made on its own crop, so ten cost at least the sum of their crops' work: the
    # sum of the ten per-segment times over the largest one's bounds the ratio from below.
    biggest = max(s["smooth_ms"] + s["distance_ms"] for s in st["segments"])
    print(f"  (sum of the ten per-segment times / the costliest one: {total / biggest:.2f}, the least "
          f"any per-crop method reaches; the shared pass is {r['large_extents_ms'] / st['ten_ms'] * 100:.1f} % of the ten)")
PY
