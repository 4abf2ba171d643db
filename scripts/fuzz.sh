#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang and Debian's libclang-rt-14-dev; docs/TESTING.md, "Fuzzing"):
# builds the `fuzz` preset (every target of tests/fuzz with AddressSanitizer + UBSan) and runs
# each for RUNS executions (default 1,000,000), starting from its corpus: the seeds in the tree
# and the shared data's files that tests/fuzz/CMakeLists.txt names (build/fuzz/tests/fuzz/
# NAME.corpus lists them, with the target's -max_len and options). Each target's growing corpus
# stays in build/fuzz/corpus-NAME, its crash inputs in build/fuzz/crash-*. A crash input worth
# keeping goes into tests/data/fuzz-regressions (named in tests/fuzz/CMakeLists.txt), where
# CTest's Fuzz.NAME replays it in every build.
#   bash scripts/fuzz.sh [RUNS]    (TARGETS="dicom-seg nrrd" picks some of the ten;
#                                   MAX_TIME=S stops each target after S seconds)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
all=(nrrd session slices dicom-header dicom-seg seg-nrrd mesh volume-headers label-names
     transfer-function)
read -r -a targets <<<"${TARGETS:-${all[*]}}"
cmake --preset fuzz >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "fuzz-$t"); done
cmake --build build/fuzz -j "$(nproc)" "${build_targets[@]}"

out=$PWD/build/fuzz
export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
for t in "${targets[@]}"; do
    list=$out/tests/fuzz/$t.corpus
    corpus=$out/corpus-$t
    mkdir -p "$corpus"
    max_len=$(sed -n 's/^max_len=//p' "$list")
    read -r -a options <<<"$(sed -n 's/^options=//p' "$list")"
    # The seeds, copied in once (a folder's files under its name, so that slices of several
    # series do not overwrite one another); a seed absent here (the shared data) is passed over.
    while IFS= read -r seed; do
        if [ -d "$seed" ]; then
            find "$seed" -type f | while IFS= read -r f; do
                cp -n "$f" "$corpus/$(basename "$(dirname "$f")")-$(basename "$f")"
            done
        elif [ -f "$seed" ]; then
            cp -n "$seed" "$corpus/"
        fi
    done < <(sed -n 's/^seed=//p' "$list")
    echo "== fuzz-$t: $runs runs from $(find "$corpus" -type f | wc -l) inputs"
    (cd "$out" && "./tests/fuzz/fuzz-$t" -runs="$runs" -max_len="$max_len" -timeout=60 \
        -max_total_time="${MAX_TIME:-0}" ${options[@]+"${options[@]}"} -print_final_stats=1 \
        "$corpus" 2>&1 | grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY|crash-" || true)
done
