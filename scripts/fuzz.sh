#!/usr/bin/env bash
# Fuzzing with libFuzzer (clang, Debian's libclang-rt-14-dev): builds each target with
# AddressSanitizer + UBSan and runs it for RUNS executions (default 1,000,000) on a seed corpus
# made from ../shared/data and the project's own files. Crash inputs land in build/fuzz/.
#   bash scripts/fuzz.sh [RUNS]          (TARGETS="dicom-seg nrrd" picks some of the ten;
#                                         MAX_TIME=S stops each target after S seconds)
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000000}
out=build/fuzz
mkdir -p "$out"
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. -Itests)
dcmtk=(-ldcmseg -ldcmfg -ldcmiod -ldcmdata -loflog -lofstd)
build() {  # name sources... (only the TARGETS asked for, when given)
    local name=$1; shift
    if [ -n "${TARGETS:-}" ] && [[ " $TARGETS " != *" ${name#fuzz-} "* ]]; then return 0; fi
    clang++ "${flags[@]}" "$@" -o "$out/$name" -lz "${dcmtk[@]}"
}
build fuzz-nrrd tests/fuzz/FuzzNrrdHeader.cpp io/NrrdReader.cpp io/ImageHeaders.cpp io/VoxelData.cpp io/LabelValues.cpp io/data/BoundedFile.cpp io/data/AtomicFile.cpp io/data/FreshMemory.cpp
build fuzz-session tests/fuzz/FuzzSession.cpp app/common/Session.cpp app/common/SettingsRanges.cpp render/ViewSettings.cpp \
    io/data/AtomicFile.cpp io/data/BoundedFile.cpp
build fuzz-slices tests/fuzz/FuzzSliceGeometry.cpp io/SliceGeometry.cpp
build fuzz-dicom-header tests/fuzz/FuzzDicomHeader.cpp io/DicomHeaders.cpp io/DicomProbe.cpp io/SliceGeometry.cpp io/LibraryLogs.cpp
build fuzz-dicom-seg tests/fuzz/FuzzDicomSeg.cpp io/DicomSeg.cpp io/DicomProbe.cpp io/LibraryLogs.cpp io/VoxelData.cpp io/data/BoundedFile.cpp
build fuzz-seg-nrrd tests/fuzz/FuzzSegNrrd.cpp io/NrrdReader.cpp io/ImageHeaders.cpp io/SlicerSegments.cpp io/VoxelData.cpp io/LabelValues.cpp io/data/BoundedFile.cpp io/data/AtomicFile.cpp io/data/FreshMemory.cpp
build fuzz-mesh tests/fuzz/FuzzMesh.cpp io/MeshFormats.cpp
build fuzz-volume-headers tests/fuzz/FuzzVolumeHeaders.cpp io/ImageHeaders.cpp io/VoxelData.cpp io/data/BoundedFile.cpp
build fuzz-label-names tests/fuzz/FuzzLabelNames.cpp io/LabelValues.cpp io/VoxelData.cpp io/data/BoundedFile.cpp
build fuzz-transfer-function tests/fuzz/FuzzTransferFunction.cpp app/common/TransferFunctions.cpp \
    render/TransferFunction.cpp io/data/BoundedFile.cpp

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
# Meshes: small files of each form (the shared footbones.ply is cut to max_len by libFuzzer).
mesh=$(seeds mesh ../shared/data/meshes/footbones.ply)
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nf 1/1 2/1 3/1\nf -1 -2 -3\n' > "$mesh/quad.obj"
printf 'solid x\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 0\n endloop\nendfacet\nendsolid x\n' > "$mesh/text.stl"
{ head -c 80 /dev/zero; printf '\001\000\000\000'; head -c 12 /dev/zero; printf '\000\000\200\077\000\000\000\000\000\000\000\000'
  printf '\000\000\000\000\000\000\200\077\000\000\000\000\000\000\000\000\000\000\000\000\000\000\200\077\000\000'; } > "$mesh/binary.stl"
printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$mesh/ascii.ply"
{ printf 'ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n'
  head -c 12 /dev/zero; printf '\000\000\200\077'; head -c 12 /dev/zero; printf '\000\000\200\077\000\000\000\000\003\000\000\000\000\001\000\000\000\002\000\000\000'; } > "$mesh/binary.ply"
# Volume headers: the start of the shared NIfTI files (decompressed), MetaImage and VTK images.
volumes=$(seeds volume-headers)
for f in ../shared/data/labels/*.nii.gz; do gzip -dc "$f" | head -c 1200 > "$volumes/$(basename "$f" .gz)" || true; done
head -c 4096 ../shared/data/volumes/engine.vti > "$volumes/engine.vti"
printf 'ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementSpacing = 1 1 2\nOffset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\nElementType = MET_SHORT\nElementDataFile = LOCAL\n0123456789abcdef' > "$volumes/local.mha"
printf 'ObjectType = Image\nNDims = 3\nDimSize = 2 2 3\nElementType = MET_UCHAR\nElementDataFile = LIST\na.raw\nb.raw\nc.raw\n' > "$volumes/list.mhd"
printf 'ObjectType = Image\nNDims = 3\nDimSize = 2 2 1\nElementType = MET_UCHAR\nCompressedData = True\nElementDataFile = LOCAL\n\170\001\001\004\000\373\377\001\002\003\004\000\030\000\013' > "$volumes/zlib.mha"
printf '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt32">\n<ImageData WholeExtent="0 1 0 1 0 0" Origin="0 0 0" Spacing="1 1 1">\n<Piece Extent="0 1 0 1 0 0">\n<PointData Scalars="v">\n<DataArray type="Int16" Name="v" format="ascii">1 2 3 4</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n' > "$volumes/ascii.vti"
printf '<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian" header_type="UInt32">\n<ImageData WholeExtent="0 1 0 0 0 0" Origin="0 0 0" Spacing="1 1 1">\n<Piece Extent="0 1 0 0 0 0">\n<PointData Scalars="v">\n<DataArray type="UInt8" Name="v" format="binary">AgAAAAEC</DataArray>\n</PointData>\n</Piece>\n</ImageData>\n</VTKFile>\n' > "$volumes/binary.vti"
labelnames=$(seeds label-names ../shared/data/labels/totalsegmentator-v2-total-names.tsv resources/samples/abdomen/label-names.tsv)
printf 'label\tname\r\n# comment\r\n0\tbackground\r\n1\tliver\tred\r\n2\tR\303\274ckenmark\r\n' > "$labelnames/crlf.tsv"
tf=$(seeds transfer-function resources/transfer-functions/*.json)

export LSAN_OPTIONS="suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"
# DCMTK's dcmseg leaks on many damaged objects (tests/fuzz/lsan.supp): LeakSanitizer's check after
# each such input stops the world and slows the target a hundredfold, so its leak checks are off;
# ASan still reports every out-of-bounds access and use-after-free. Those leaks also grow the
# process by about 5 MB per thousand inputs, hence the larger memory limit.
declare -A extra=([dicom-seg]="-detect_leaks=0 -rss_limit_mb=8000")
declare -A maxlen=([nrrd]=4096 [session]=4096 [slices]=4096 [dicom-header]=4096 [dicom-seg]=12000 [seg-nrrd]=4096
                  [mesh]=4096 [volume-headers]=4096 [label-names]=4096 [transfer-function]=4096)
for t in ${TARGETS:-nrrd session slices dicom-header dicom-seg seg-nrrd mesh volume-headers label-names transfer-function}; do
    echo "== fuzz-$t: $runs runs"
    (cd "$out" && "./fuzz-$t" -runs="$runs" -max_len="${maxlen[$t]}" -timeout=60 -max_total_time="${MAX_TIME:-0}" ${extra[$t]:-} -print_final_stats=1 "corpus-$t" 2>&1 |
        grep -E "stat::number_of_executed_units|Done|ERROR|SUMMARY|crash-" || true)
done
