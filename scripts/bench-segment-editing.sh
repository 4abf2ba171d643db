#!/usr/bin/env bash
# Benchmark: the Segment Editor's core (segmentation/SegmentEditing.h, EditHistory.h) on a
# 512x512x600 CT made at benchmark time: a threshold preview change (target 200 ms), growing from
# one seed (2 s), undo (100 ms) and the memory an undo step holds (at most 1 bit a voxel).
#   bash scripts/bench-segment-editing.sh [BUILD_DIR] [--from-json]
#     (default build/release; JSON written to BUILD_DIR/bench-segment-editing.json; --from-json
#      prints the table of an earlier run without running it again)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
json="$build/bench-segment-editing.json"
if [ "${2:-}" != "--from-json" ]; then
    [ -x "$build/bench/clearview-segment-edit-bench" ] ||
        cmake --build "$build" --target clearview-segment-edit-bench
    "$build/bench/clearview-segment-edit-bench" "$json" >/dev/null
fi
python3 - "$json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
def verdict(ok): return "holds" if ok else "MISSED"
g = "x".join(map(str, r["grid"]))
print(f"Segment Editor core, {g} CT ({r['voxels'] / 1e6:.0f} M voxels), {r['threads']} threads; "
      f"a mask {r['mask_bytes'] / 2**20:.1f} MiB")
print(f"threshold preview change: {r['threshold_preview_ms']:.0f} ms median, "
      f"{r['threshold_preview_max_ms']:.0f} ms worst (target 200 ms): "
      f"{verdict(r['threshold_preview_max_ms'] <= 200)}")
print(f"grow from one seed (threshold + connected part, {r['grown_voxels']} of "
      f"{r['threshold_voxels']} voxels): {r['grow_from_seed_ms']:.0f} ms (target 2000 ms): "
      f"{verdict(r['grow_from_seed_ms'] <= 2000)}")
s, t = r["stroke"], r["threshold_step"]
worst = max(r["undo_threshold_ms"], r["undo_stroke_ms"], r["redo_threshold_ms"], r["redo_stroke_ms"])
print(f"undo of a brush stroke ({s['changed_voxels']} voxels): {r['undo_stroke_ms']:.2f} ms; "
      f"of a threshold over the volume ({t['changed_voxels']} voxels): {r['undo_threshold_ms']:.1f} ms; "
      f"redo {r['redo_stroke_ms']:.2f} / {r['redo_threshold_ms']:.1f} ms (target 100 ms): "
      f"{verdict(worst <= 100 and r['undo_restores_exactly'])}")
print(f"undo memory: the stroke {s['undo_bytes']} bytes as {s['held_as']} "
      f"({s['bits_per_voxel_of_volume']:.2e} bits a voxel), the threshold {t['undo_bytes'] / 2**20:.1f} MiB "
      f"as {t['held_as']} ({t['bits_per_voxel_of_volume']:.3f} bits a voxel); "
      f"the history {r['history_bits_per_voxel_per_step']:.3f} bits a voxel a step (target <= 1): "
      f"{verdict(max(s['bits_per_voxel_of_volume'], t['bits_per_voxel_of_volume']) <= 1)}")
print(f"also: largest island {r['islands_largest_ms']:.0f} ms, margin +2 mm {r['margin_2mm_ms']:.0f} ms, "
      f"-2 mm {r['margin_minus_2mm_ms']:.0f} ms, fill holes {r['fill_holes_ms']:.0f} ms, "
      f"scissors {r['scissors_ms']:.0f} ms, a brush dab {r['brush_dab_ms']:.2f} ms")
PY
