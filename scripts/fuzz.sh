#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang, Debian's libclang-rt-14-dev): builds each target with
# AddressSanitizer + UBSan and runs it for RUNS executions (default 1,000,000) on a seed corpus
# made from ../shared/data and the project's own files. Crash inputs land in build/fuzz/.
#   bash scripts/fuzz.sh [RUNS]          (TARGETS="dicom-seg nrrd" picks some of the six)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
out=build/fuzz
mkdir -p "$out"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. -Itests)
dcmtk=(-ldcmseg -ldcmfg -ldcmiod -ldcmdata -loflog -lofstd)
build() {  # name sources...
    local name=$1; shift
    clang++ "${flags[@]}" "$@" -o "$out/$name" -lz "${dcmtk[@]}"
}
build fuzz-nrrd tests/fuzz/FuzzNrrdHeader.cpp io/NrrdReader.cpp io/data/AtomicFile.cpp
build fuzz-session tests/fuzz/FuzzSession.cpp app/common/Session.cpp render/ViewSettings.cpp io/data/AtomicFile.cpp
build fuzz-slices tests/fuzz/FuzzSliceGeometry.cpp io/SliceGeometry.cpp
build fuzz-dicom-header tests/fuzz/FuzzDicomHeader.cpp io/DicomHeaders.cpp io/DicomProbe.cpp io/SliceGeometry.cpp io/LibraryLogs.cpp
build fuzz-dicom-seg tests/fuzz/FuzzDicomSeg.cpp io/DicomSeg.cpp io/DicomProbe.cpp io/LibraryLogs.cpp
build fuzz-seg-nrrd tests/fuzz/FuzzSegNrrd.cpp io/NrrdReader.cpp io/SlicerSegments.cpp io/data/AtomicFile.cpp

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
# DICOM headers: the first 4 KB of slices of every CT series and transfer syntax (the pixel data
# cut off, as a damaged file would be).
header=$(seeds dicom-header)
for f in ../shared/data/ct/*/* ../shared/data/syntax/*.dcm; do
    [ -f "$f" ] && head -c 4096 "$f" > "$header/$(basename "$(dirname "$f")")-$(basename "$f")"
done
dicomseg=$(seeds dicom-seg ../shared/data/seg/dcmqi/sparse-labelmap-noppv.dcm ../shared/data/syntax/liver_rle.dcm \
    ../shared/data/syntax/liver_j2k.dcm)
cp -f ../shared/data/seg/dcmqi/23x38x3/seg/label.seg "$dicomseg/23x38x3.seg"
cp -f ../shared/data/seg/dcmqi/24x38x3/seg/label.seg "$dicomseg/24x38x3.seg"
segnrrd=$(seeds seg-nrrd tests/data/fuzz-seeds/*.seg.nrrd)
for f in ../shared/data/seg/dcmqi/*.nrrd; do head -c 2000 "$f" > "$segnrrd/$(basename "$f").header"; done

export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
# DCMTK's dcmseg leaks on many damaged objects (tests/fuzz/lsan.supp): LeakSanitizer's check after
# each such input stops the world and slows the target a hundredfold, so its leak checks are off;
# ASan still reports every out-of-bounds access and use-after-free. Those leaks also grow the
# process by about 5 MB per thousand inputs, hence the larger memory limit.
declare -A extra=([dicom-seg]="-detect_leaks=0 -rss_limit_mb=8000")
declare -A maxlen=([nrrd]=4096 [session]=4096 [slices]=4096 [dicom-header]=4096 [dicom-seg]=12000 [seg-nrrd]=4096)
for t in ${TARGETS:-nrrd session slices dicom-header dicom-seg seg-nrrd}; do
    echo "== fuzz-$t: $runs runs"
    (cd "$out" && "./fuzz-$t" -runs="$runs" -max_len="${maxlen[$t]}" -timeout=60 ${extra[$t]:-} -print_final_stats=1 "corpus-$t" 2>&1 |
        grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY|crash-" || true)
done
