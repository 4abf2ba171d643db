#!/usr/bin/env bash
# Benchmarks of exports and of a large study (docs/TESTING.md, Benchmarks):
#  - exports: annotated 2000x1500 and 4000x3000 images of the bundled samples, tile by tile as the
#    window makes them (phases: tiles, annotations, PNG), and the same frame rendered whole;
#    target 4000x3000 in at most 4x the time of 2000x1500;
#  - a large study: a 512x512x3000 DICOM series (1.5 GB, written once into BUILD_DIR and kept)
#    rendered by clearview-render with the default volume budget and with --volume-budget 512;
#    read time (--info), peak memory (the child's VmHWM) over the budget, target at most 1.5.
#   bash scripts/bench-exports.sh [BUILD_DIR]   (default build/release; JSON in BUILD_DIR)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
for t in clearview-export-bench clearview-large-bench; do
    [ -x "$build/bench/$t" ] || cmake --build "$build" --target "$t" clearview-render
done
mkdir -p "$build/bench-exports"
echo "== exports =="
"$build/bench/clearview-export-bench" "$build/bench-exports.json" "$build/bench-exports"
echo "== a 512x512x3000 CT =="
"$build/bench/clearview-large-bench" "$build/bench-large.json" \
    "$build/bench-series-512x512x3000" "$build/app/clearview-render"
python3 - "$build/bench-exports.json" "$build/bench-large.json" <<'PY'
import json, sys
ex = json.load(open(sys.argv[1]))["exports"]
large = json.load(open(sys.argv[2]))
def verdict(ok): return "holds" if ok else "MISSED"
for a in ex:
    if "ratio_4000_over_2000" in a:
        r = a["ratio_4000_over_2000"]
        print(f"export 4000x3000 / 2000x1500 ({a['sample']}): {r:.2f}, CPU time "
              f"{a['cpu_ratio_4000_over_2000']:.2f} (target <= 4): {verdict(r <= 4)}")
print(f"512x512x3000 CT: read {large['read_s']:.1f} s (--info), "
      f"baseline process {large['baseline_peak_mb']:.0f} MB")
for run in large["runs"]:
    print(f"512x512x3000 CT, budget {run['budget_mb']:.0f} MB: {run['wall_s']:.1f} s "
          f"(read {run['read_ms'] / 1e3:.1f} s), "
          f"peak {run['peak_mb']:.0f} MB = {run['peak_over_budget']:.2f} x the budget "
          f"(target <= 1.5): {verdict(run['holds'])}")
PY
