#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang, Debian's libclang-rt-14-dev): builds each target with
# AddressSanitizer + UBSan and runs it for RUNS executions (default 1,000,000) on a seed corpus
# made from ../shared/data and the project's own files. Crash inputs land in build/fuzz/.
#   bash scripts/fuzz.sh [RUNS]
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
out=build/fuzz
mkdir -p "$out"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. )
build() {  # name sources...
    local name=$1; shift
    clang++ "${flags[@]}" "$@" -o "$out/$name" -lz
}
build fuzz-nrrd tests/fuzz/FuzzNrrdHeader.cpp io/NrrdReader.cpp io/data/AtomicFile.cpp
build fuzz-session tests/fuzz/FuzzSession.cpp app/common/Session.cpp render/ViewSettings.cpp io/data/AtomicFile.cpp
build fuzz-slices tests/fuzz/FuzzSliceGeometry.cpp io/SliceGeometry.cpp

seeds() {  # name files...
    local dir="$out/corpus-$1"; shift
    mkdir -p "$dir"
    for f in "$@"; do [ -f "$f" ] && cp -f "$f" "$dir/" || true; done
    echo "$dir"
}
nrrd=$(seeds nrrd ../shared/data/volumes/headsq/quarter.nhdr)
head -c 400 ../shared/data/volumes/tooth.nrrd > "$nrrd/tooth-header"
for f in ../shared/data/seg/dcmqi/*.nrrd; do head -c 2000 "$f" > "$nrrd/$(basename "$f").header"; done
session=$(seeds session resources/presets/*.json)
slices=$(seeds slices)
head -c 1024 /dev/urandom > "$slices/random"

for t in nrrd session slices; do
    corpus="$out/corpus-$t"
    echo "== fuzz-$t: $runs runs"
    (cd "$out" && "./fuzz-$t" -runs="$runs" -max_len=4096 -timeout=10 -print_final_stats=1 "corpus-$t" 2>&1 |
        grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY|crash-" || true)
done
