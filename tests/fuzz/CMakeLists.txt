# The fuzz targets (docs/TESTING.md, "Fuzzing"). Each target is one file with the libFuzzer entry
# point LLVMFuzzerTestOneInput and a corpus: seeds kept in the tree (tests/data/fuzz-seeds/NAME,
# the finds kept as regressions in tests/data/fuzz-regressions) and files of the shared data.
#
# Every build (GCC as CI builds, or any compiler): cv_fuzz_replay_NAME, the target's entry point
# linked against the project's own libraries with a small driver (FuzzReplay.cpp), and the CTest
# test Fuzz.NAME (label fuzz) that replays the whole corpus through it; the asan preset runs the
# same under AddressSanitizer and UBSan. No libFuzzer is needed.
#
# With -DCLEARVIEW_FUZZ=ON (clang only: `cmake --preset fuzz`, scripts/fuzz.sh): fuzz-NAME, the
# libFuzzer programs with ASan and UBSan, and NAME.corpus in this build folder, the seeds and
# options scripts/fuzz.sh starts each from. The libraries that include ITK cannot be built by
# clang (Debian's ITK 5.2 headers accept GCC only), so the libFuzzer programs link
# cv_fuzz_sources, the ITK-free sources the targets reach, compiled here with coverage.

set(CV_FUZZ_SEEDS ${CMAKE_SOURCE_DIR}/tests/data/fuzz-seeds)
set(CV_FUZZ_REGRESSIONS ${CMAKE_SOURCE_DIR}/tests/data/fuzz-regressions)
set(CV_SHARED ${CLEARVIEW_SHARED_DATA})

if(CLEARVIEW_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
        message(FATAL_ERROR "CLEARVIEW_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
    endif()
    set(CV_FUZZ_FLAGS -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined
        -fno-sanitize-recover=undefined)
    find_package(DCMTK REQUIRED CONFIG)
    find_package(ZLIB REQUIRED)
    add_library(cv_fuzz_sources STATIC
        ${CMAKE_SOURCE_DIR}/io/NrrdReader.cpp ${CMAKE_SOURCE_DIR}/io/ImageHeaders.cpp
        ${CMAKE_SOURCE_DIR}/io/VoxelData.cpp ${CMAKE_SOURCE_DIR}/io/LabelValues.cpp
        ${CMAKE_SOURCE_DIR}/io/SliceGeometry.cpp ${CMAKE_SOURCE_DIR}/io/DicomHeaders.cpp
        ${CMAKE_SOURCE_DIR}/io/DicomProbe.cpp ${CMAKE_SOURCE_DIR}/io/LibraryLogs.cpp
        ${CMAKE_SOURCE_DIR}/io/DicomSeg.cpp ${CMAKE_SOURCE_DIR}/io/SlicerSegments.cpp
        ${CMAKE_SOURCE_DIR}/io/MeshFormats.cpp ${CMAKE_SOURCE_DIR}/core/BoundedFile.cpp
        ${CMAKE_SOURCE_DIR}/core/AtomicFile.cpp ${CMAKE_SOURCE_DIR}/core/FreshMemory.cpp
        ${CMAKE_SOURCE_DIR}/app/common/Session.cpp ${CMAKE_SOURCE_DIR}/app/common/SettingsSchema.cpp
        ${CMAKE_SOURCE_DIR}/app/common/TransferFunctions.cpp
        ${CMAKE_SOURCE_DIR}/app/common/SegmentRecipe.cpp ${CMAKE_SOURCE_DIR}/app/common/Measurement.cpp
        ${CMAKE_SOURCE_DIR}/app/common/SlicePlane.cpp
        ${CMAKE_SOURCE_DIR}/render/ViewSettings.cpp ${CMAKE_SOURCE_DIR}/render/TransferFunction.cpp)
    target_include_directories(cv_fuzz_sources PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests)
    target_compile_options(cv_fuzz_sources PUBLIC ${CV_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
    target_compile_definitions(cv_fuzz_sources PUBLIC CLEARVIEW_FUZZ_STANDALONE)
    # Each program keeps the functions it reaches: the files above also hold functions that call
    # into the readers and fonts, which these programs never reach and do not link. The coverage
    # tables (__sancov_*, found through __start_/__stop_ symbols) would otherwise keep every
    # function: -z start-stop-gc lets them go with their function (GNU ld 2.37 and later).
    target_compile_options(cv_fuzz_sources PUBLIC -ffunction-sections -fdata-sections)
    target_link_options(cv_fuzz_sources PUBLIC -fsanitize=address,undefined -Wl,--gc-sections
                        -Wl,-z,start-stop-gc)
    target_link_libraries(cv_fuzz_sources PUBLIC nlohmann_json::nlohmann_json ZLIB::ZLIB
                          DCMTK::dcmseg DCMTK::dcmfg DCMTK::dcmiod DCMTK::dcmdata)
    add_custom_target(cv_fuzz_targets)
else()
    add_library(cv_fuzz_replay_main STATIC FuzzReplay.cpp)
    target_link_libraries(cv_fuzz_replay_main PRIVATE cv_warnings)
endif()

# cv_fuzz_target(NAME SOURCE MAX_LEN LIBRARIES lib... SEEDS path... SHARED path... [OPTIONS opt...])
#   LIBRARIES  what the replay links (the libFuzzer program links cv_fuzz_sources)
#   SEEDS      files or folders in the tree; SHARED, under the shared data (may be absent)
#   MAX_LEN    the longest input, in bytes (libFuzzer's -max_len; longer seeds are cut)
#   OPTIONS    further libFuzzer options for scripts/fuzz.sh
function(cv_fuzz_target name source max_len)
    cmake_parse_arguments(F "" "" "LIBRARIES;SEEDS;SHARED;OPTIONS" ${ARGN})
    set(shared)
    foreach(p IN LISTS F_SHARED)
        list(APPEND shared ${CV_SHARED}/${p})
    endforeach()
    if(CLEARVIEW_FUZZ)
        add_executable(fuzz-${name} ${source})
        target_link_libraries(fuzz-${name} PRIVATE cv_fuzz_sources)
        target_compile_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
        target_link_options(fuzz-${name} PRIVATE -fsanitize=fuzzer)
        add_dependencies(cv_fuzz_targets fuzz-${name})
        list(JOIN F_OPTIONS " " options)
        set(list "max_len=${max_len}\noptions=${options}\n")
        foreach(p IN LISTS F_SEEDS)
            string(APPEND list "seed=${p}\n")
        endforeach()
        foreach(p IN LISTS shared)
            string(APPEND list "seed=${p}\n")
        endforeach()
        file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}.corpus "${list}")
    else()
        add_executable(cv_fuzz_replay_${name} ${source})
        target_include_directories(cv_fuzz_replay_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
        target_link_libraries(cv_fuzz_replay_${name} PRIVATE cv_fuzz_replay_main ${F_LIBRARIES}
                              cv_warnings)
        add_test(NAME Fuzz.${name}
                 COMMAND cv_fuzz_replay_${name} --max-len=${max_len} ${F_SEEDS} --optional ${shared})
        set_tests_properties(Fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
    endif()
endfunction()

find_package(DCMTK REQUIRED CONFIG)
file(GLOB CV_FUZZ_GDCM_ABORTS ${CV_FUZZ_REGRESSIONS}/gdcm-*.dcm)
file(GLOB CV_FUZZ_DCMTK_THROWS ${CV_FUZZ_REGRESSIONS}/dcmtk-*.dcm)
file(GLOB CV_FUZZ_PRESETS ${CMAKE_SOURCE_DIR}/resources/presets/*.json)
file(GLOB CV_FUZZ_TRANSFER_FUNCTIONS ${CMAKE_SOURCE_DIR}/resources/transfer-functions/*.json)

cv_fuzz_target(nrrd FuzzNrrdHeader.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/seg-nrrd
               SHARED volumes/headsq/quarter.nhdr volumes/tooth.nrrd seg/dcmqi)
cv_fuzz_target(session FuzzSession.cpp 4096 LIBRARIES cv_appcommon
               SEEDS ${CV_FUZZ_PRESETS} ${CMAKE_SOURCE_DIR}/tests/data/sessions)
cv_fuzz_target(slices FuzzSliceGeometry.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/slices)
# DICOM headers: the first 4 KB of every slice (the pixel data cut off, as in a damaged file).
cv_fuzz_target(dicom-header FuzzDicomHeader.cpp 4096 LIBRARIES cv_io DCMTK::dcmdata
               SEEDS ${CV_FUZZ_DCMTK_THROWS} ${CMAKE_SOURCE_DIR}/resources/samples/head
               SHARED ct syntax)
# DCMTK's dcmseg leaks on many damaged objects (lsan.supp): LeakSanitizer's check after each such
# input stops the world and slows the target a hundredfold, so its leak checks are off (ASan still
# reports every out-of-bounds access and use-after-free); the leaks also grow the process by about
# 5 MB per thousand inputs, hence the larger memory limit.
cv_fuzz_target(dicom-seg FuzzDicomSeg.cpp 12000 LIBRARIES cv_io DCMTK::dcmdata
               SEEDS ${CV_FUZZ_GDCM_ABORTS}
               SHARED seg/dcmqi/sparse-labelmap-noppv.dcm seg/dcmqi/23x38x3/seg/label.seg
                      seg/dcmqi/24x38x3/seg/label.seg syntax/liver_rle.dcm syntax/liver_j2k.dcm
               OPTIONS -detect_leaks=0 -rss_limit_mb=8000)
cv_fuzz_target(seg-nrrd FuzzSegNrrd.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/seg-nrrd SHARED seg/dcmqi)
cv_fuzz_target(mesh FuzzMesh.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/mesh SHARED meshes/footbones.ply)
cv_fuzz_target(volume-headers FuzzVolumeHeaders.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/volume-headers
               SHARED volumes/engine.vti volumes/lidc-chest-8bit.mha volumes/headsq/quarter.nhdr)
cv_fuzz_target(label-names FuzzLabelNames.cpp 4096 LIBRARIES cv_io
               SEEDS ${CV_FUZZ_SEEDS}/label-names ${CMAKE_SOURCE_DIR}/resources/samples/abdomen/label-names.tsv
               SHARED labels/totalsegmentator-v2-total-names.tsv)
cv_fuzz_target(transfer-function FuzzTransferFunction.cpp 4096 LIBRARIES cv_appresources
               SEEDS ${CV_FUZZ_TRANSFER_FUNCTIONS})
