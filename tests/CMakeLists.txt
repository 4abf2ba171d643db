find_package(GTest REQUIRED)
find_package(Qt6 REQUIRED COMPONENTS Test)
find_package(DCMTK REQUIRED CONFIG)
find_package(SQLite3 REQUIRED)
include(GoogleTest)

# Test support, each file compiled once (docs/TESTING.md, "Support libraries").
set(CV_TEST_OUTPUT ${CMAKE_BINARY_DIR}/test-output)
# cv_test_support: where the tests read and write (the shared data, with the skip when it is
# absent; the output folder), image comparison against baselines. Render and the app's small file
# formats only, so the GL tests stay free of ITK, DCMTK and VTK.
add_library(cv_test_support STATIC support/Paths.cpp support/ImageCompare.cpp support/Fixtures.cpp)
target_include_directories(cv_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cv_test_support PUBLIC cv_render cv_appresources GTest::gtest PRIVATE cv_warnings)
target_compile_definitions(cv_test_support PUBLIC
    CLEARVIEW_SHARED_DATA="${CLEARVIEW_SHARED_DATA}"
    CLEARVIEW_TEST_OUTPUT="${CV_TEST_OUTPUT}"
    CLEARVIEW_BASELINES="${CMAKE_CURRENT_SOURCE_DIR}/baselines"
    CLEARVIEW_SAMPLE_DIR="${CLEARVIEW_SAMPLE_DIR}"
    CLEARVIEW_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    CLEARVIEW_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/data/fuzz-regressions"
    CLEARVIEW_SHADER_SOURCE_DIR="${CMAKE_SOURCE_DIR}/shaders")
# cv_test_main: main() of the test programs without a window, render set up as the programs do.
add_library(cv_test_main STATIC support/TestMain.cpp)
target_link_libraries(cv_test_main PUBLIC cv_appresources GTest::gtest PRIVATE cv_warnings)
# cv_test_support_app: clearview-render run as a user runs it, hostile inputs made at test time
# (readers' corpus, DICOM, series written), DICOM checks (dciodvfy, every shared series), the
# peers the tests start (Orthanc, hostile servers) and movies read back.
add_library(cv_test_support_app STATIC support/RunCli.cpp support/HostileCorpus.cpp
            support/HostileDicom.cpp support/SeriesWriter.cpp support/DicomChecks.cpp
            support/Orthanc.cpp support/HostileServer.cpp support/MovieRead.cpp)
target_link_libraries(cv_test_support_app PUBLIC cv_test_support cv_appcommon nlohmann_json::nlohmann_json
                      DCMTK::dcmdata PRIVATE PkgConfig::CV_FFMPEG cv_warnings)
target_compile_definitions(cv_test_support_app PUBLIC CLEARVIEW_RENDER_EXE="$<TARGET_FILE:clearview-render>")
add_dependencies(cv_test_support_app clearview-render)

# The permission tests skip as root (root reads and writes past any permission), and CI runs as
# root: each is run again as `nobody` (support/as-non-root.sh, setpriv), where it must pass.
function(cv_add_non_root_test name program cases labels)
    add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/as-non-root.sh
             $<TARGET_FILE:${program}> ${cases})
    set_tests_properties(${name} PROPERTIES LABELS "${labels}" SKIP_RETURN_CODE 77 TIMEOUT 120)
endfunction()

# The CPU reference renderer, the oracle of the GL tests: test-only, nothing shipped links it.
add_library(cv_render_reference STATIC reference/ReferenceRenderer.cpp)
target_include_directories(cv_render_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cv_render_reference PUBLIC cv_render PRIVATE cv_warnings)

# unit: pure logic, no GL, no data sets. The base layers' own tests (core and segmentation,
# linking nothing else) are an executable of their own, which CI also builds and runs under
# AddressSanitizer and UBSan (scripts/ci-checks.sh).
add_executable(cv_base_tests unit/CoreTest.cpp unit/LabelOpsTest.cpp unit/VolumeFitTest.cpp
               unit/SegmentPrepTest.cpp unit/SegmentEditingTest.cpp)
target_link_libraries(cv_base_tests PRIVATE cv_seg cv_core cv_warnings GTest::gtest_main)
gtest_discover_tests(cv_base_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

add_executable(cv_unit_tests unit/GeometryTest.cpp unit/SettingsTest.cpp unit/FilesTest.cpp
               unit/SliceGeometryTest.cpp unit/SlicePlaneTest.cpp unit/BrickMaximaTest.cpp
               unit/ClosestApproachTest.cpp unit/BodyMaskTest.cpp unit/DataKeyTest.cpp
               unit/SegmentSurfaceTest.cpp unit/MeasurementTest.cpp unit/StudyDefaultsTest.cpp
               unit/RenderSetupTest.cpp unit/MovingResolutionTest.cpp)
target_link_libraries(cv_unit_tests PRIVATE cv_cli cv_seg cv_render cv_test_support cv_warnings cv_test_main)
gtest_discover_tests(cv_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
cv_add_non_root_test(Permissions.OutputFolder cv_unit_tests
                     OutputFiles.AFolderOneMayNotWriteIntoIsRefusedNamingTheFile unit)

# gl: the renderer (no Qt, ITK, DCMTK, VTK) and the pure segmentation algorithms: GLSL against
# C++ twins, analytic phantoms, whole frames against the CPU reference renderer.
add_executable(cv_gl_tests gl/ShaderTwinTest.cpp gl/RendererTest.cpp gl/ReferenceTest.cpp
               gl/GlStateTest.cpp gl/ShaderConstantsTest.cpp gl/LayerValuesTest.cpp
               gl/ProgramCacheTest.cpp)
target_link_libraries(cv_gl_tests PRIVATE cv_render cv_render_reference cv_appresources cv_seg cv_test_support
                      cv_warnings cv_test_main)
gtest_discover_tests(cv_gl_tests PROPERTIES LABELS gl DISCOVERY_TIMEOUT 60)

# data: readers and image baselines on ../shared/data.
add_executable(cv_data_tests data/ReadersTest.cpp data/HostileReadersTest.cpp data/ImageTest.cpp data/SyntaxTest.cpp data/BodyMaskDataTest.cpp
               data/HotspotTest.cpp data/TiledExportTest.cpp data/SegmentColorsTest.cpp)
target_link_libraries(cv_data_tests PRIVATE cv_test_support_app cv_warnings cv_test_main)
gtest_discover_tests(cv_data_tests PROPERTIES LABELS data DISCOVERY_TIMEOUT 60)

# threads: loading, cancelling and segment preparation from several threads (ThreadSanitizer:
# scripts/tsan.sh).
add_executable(cv_thread_tests threads/LoadingThreadsTest.cpp)
target_link_libraries(cv_thread_tests PRIVATE cv_appcommon cv_seg cv_test_support cv_warnings cv_test_main)
gtest_discover_tests(cv_thread_tests PROPERTIES LABELS threads DISCOVERY_TIMEOUT 60)

# app: the CLI as a program, and the window's real widgets under Xvfb.
add_executable(cv_cli_tests app/CliTest.cpp app/BadInputTest.cpp app/GraphicsFailureTest.cpp app/OutputsTest.cpp
               app/ClosestCliTest.cpp app/SegmentStlCliTest.cpp app/SliceCliTest.cpp
               app/CliParityTest.cpp)
target_link_libraries(cv_cli_tests PRIVATE cv_test_support_app cv_warnings cv_test_main)
# --slice's slabs against slabs computed from the CT as ITK itself reads it, apart from io/.
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI)
target_include_directories(cv_cli_tests SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(cv_cli_tests PRIVATE ${ITK_LIBRARIES})
gtest_discover_tests(cv_cli_tests PROPERTIES LABELS app DISCOVERY_TIMEOUT 60)
cv_add_non_root_test(Permissions.UnreadableVolume cv_cli_tests BadInput.UnreadableFile app)

# Report images: annotations, header, Secondary Captures of every shared series, movies.
add_executable(cv_report_tests app/ReportImageTest.cpp)
target_link_libraries(cv_report_tests PRIVATE cv_test_support_app cv_warnings cv_test_main)
gtest_discover_tests(cv_report_tests PROPERTIES LABELS app DISCOVERY_TIMEOUT 60)

# Hostile DICOM made at test time from the shared series, through the library and the CLI; made
# segments written and read back.
add_executable(cv_dicom_tests data/DicomHostileTest.cpp app/LargeStudyMemoryTest.cpp data/HonestPicturesTest.cpp
               app/MadeSegmentsCliTest.cpp)
target_link_libraries(cv_dicom_tests PRIVATE cv_test_support_app cv_warnings cv_test_main)
gtest_discover_tests(cv_dicom_tests PROPERTIES LABELS data DISCOVERY_TIMEOUT 60)
cv_add_non_root_test(Permissions.UnreadableSlice cv_dicom_tests
                     DicomHostile.UnreadableSliceIsNamedAsUnreadable data)

# archive: clearview-render against its own Orthanc on loopback. One process for the whole
# binary: the fixture starts one Orthanc for every test and stops it at the end.
add_executable(cv_archive_tests archive/ArchiveTest.cpp)
target_link_libraries(cv_archive_tests PRIVATE cv_net cv_test_support_app cv_warnings cv_test_main)
add_test(NAME Archive.Orthanc COMMAND cv_archive_tests)
set_tests_properties(Archive.Orthanc PROPERTIES LABELS "app;archive" TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
# Damaged study stores through the CLI, against its own Orthanc (--store-check, --store-rebuild,
# fetched again): one process, one Orthanc, as above.
add_executable(cv_store_damage_tests archive/StoreDamageTest.cpp)
target_link_libraries(cv_store_damage_tests PRIVATE cv_test_support_app SQLite::SQLite3 cv_warnings cv_test_main)
add_test(NAME Archive.StoreDamage COMMAND cv_store_damage_tests)
set_tests_properties(Archive.StoreDamage PROPERTIES LABELS "app;archive" TIMEOUT 300
                     SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")
# Archives that misbehave: a hostile DICOMweb service and a silent DIMSE peer started by the test.
add_executable(cv_hostile_archive_tests archive/HostileArchiveTest.cpp)
target_link_libraries(cv_hostile_archive_tests PRIVATE cv_net cv_test_support_app cv_warnings cv_test_main)
add_test(NAME Archive.Hostile COMMAND cv_hostile_archive_tests)
set_tests_properties(Archive.Hostile PROPERTIES LABELS "app;archive" TIMEOUT 300)
# The local study store and the node parser, without an archive.
add_executable(cv_store_tests archive/StudyStoreTest.cpp archive/MultipartTest.cpp)
target_link_libraries(cv_store_tests PRIVATE cv_net cv_io cv_test_support_app SQLite::SQLite3 cv_warnings
                      cv_test_main)
gtest_discover_tests(cv_store_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# batch: clearview-render --batch as a department runs it (tests/batch/batch-test.sh): continue-on-error,
# a crashing and a hanging job, bad lists; a batch killed part-way and resumed; the same list through
# a single-node Slurm cluster (slurm-wlm + munge, started and stopped by the test) as a job array.
foreach(mode IN ITEMS local resume slurm)
    add_test(NAME Batch.${mode}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch/batch-test.sh ${mode} $<TARGET_FILE:clearview-render>
                     ${CMAKE_SOURCE_DIR} ${CLEARVIEW_SHARED_DATA} ${CV_TEST_OUTPUT}/batch-${mode})
    set_tests_properties(Batch.${mode} PROPERTIES LABELS "app;batch" SKIP_RETURN_CODE 77 TIMEOUT 300
                         ENVIRONMENT "CLEARVIEW_SAMPLES=${CLEARVIEW_SAMPLE_DIR}")
endforeach()

if(TARGET cv_gui)
    set(CMAKE_AUTOMOC ON)
    # Without a DISPLAY the binaries re-run themselves under xvfb-run (tests/app/GuiTestMain.cpp,
    # their main(), in cv_test_support_gui).
    find_program(XVFB_RUN xvfb-run REQUIRED)
    add_library(cv_test_support_gui STATIC app/GuiTestMain.cpp app/ShownWindow.cpp)
    target_link_libraries(cv_test_support_gui PUBLIC cv_gui cv_test_support_app Qt6::Test GTest::gtest
                          PRIVATE cv_warnings)
    # cv_gui_test(NAME SOURCES...): one window test program, its tests labelled app.
    function(cv_gui_test name)
        add_executable(${name} ${ARGN})
        target_link_libraries(${name} PRIVATE cv_test_support_gui cv_warnings)
        gtest_discover_tests(${name} PROPERTIES LABELS app DISCOVERY_TIMEOUT 120)
    endfunction()
    cv_gui_test(cv_gui_tests app/GuiTest.cpp app/MenuGuiTest.cpp app/WindowFilesGuiTest.cpp)
    # Exports tile by tile with a progress bar and Cancel.
    cv_gui_test(cv_export_gui_tests app/ExportGuiTest.cpp)
    # Report exports from the window: Secondary Capture at any size, movies, Cancel.
    cv_gui_test(cv_report_gui_tests app/ReportGuiTest.cpp)
    # The window's archive dialog against its own Orthanc on loopback.
    add_executable(cv_archive_gui_tests app/ArchiveGuiTest.cpp)
    target_link_libraries(cv_archive_gui_tests PRIVATE cv_test_support_gui cv_warnings)
    gtest_discover_tests(cv_archive_gui_tests PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 120)
    # Two labels: CMake 3.25's PROPERTIES splits a list, so they are set once the tests are known.
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cv_archive_gui_labels.cmake
         "set_tests_properties(\${cv_archive_gui_tests_TESTS} PROPERTIES LABELS \"app;archive\")\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
                 ${CMAKE_CURRENT_BINARY_DIR}/cv_archive_gui_labels.cmake)
    # Segments shown one by one as their surfaces are ready.
    cv_gui_test(cv_segment_gui_tests app/SegmentReadyGuiTest.cpp)
    # The slice views for reading; the CT read here with ITK itself, apart from io/.
    find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIONIFTI)
    cv_gui_test(cv_slice_views_gui_tests app/SliceViewsGuiTest.cpp)
    target_include_directories(cv_slice_views_gui_tests SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
    target_link_libraries(cv_slice_views_gui_tests PRIVATE ${ITK_LIBRARIES})
    # The reading room: layouts kept in sessions, the slice views' texts, the 3D ruler among the
    # measurements, Study Information on the GE head, the status bar at 1366x768.
    cv_gui_test(cv_reading_room_gui_tests app/ReadingRoomGuiTest.cpp)
    # Segmentations opened in the window, the segment list, undo/redo; the Segment Editor dock
    # against the CLI's --segment-add.
    cv_gui_test(cv_segment_list_gui_tests app/SegmentListGuiTest.cpp app/SegmentEditorGuiTest.cpp)
    add_test(NAME App.WindowShowsTheSampleAndQuits
             COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:clearview> -DOUT=${CV_TEST_OUTPUT}/window.png
                     -DXVFB_RUN=${XVFB_RUN} -P ${CMAKE_CURRENT_SOURCE_DIR}/app/WindowScreenshot.cmake)
    set_tests_properties(App.WindowShowsTheSampleAndQuits PROPERTIES LABELS app)
    add_test(NAME App.WindowIsSharpOnHiDpi
             COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:clearview> -DOUT=${CV_TEST_OUTPUT}/window-hidpi.png
                     -DXVFB_RUN=${XVFB_RUN} -DSCALE=2 -P ${CMAKE_CURRENT_SOURCE_DIR}/app/WindowScreenshot.cmake)
    set_tests_properties(App.WindowIsSharpOnHiDpi PROPERTIES LABELS app)
    add_test(NAME App.HelpAndUsageErrorsNeedNoDisplay
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/help-test.sh $<TARGET_FILE:clearview>)
    set_tests_properties(App.HelpAndUsageErrorsNeedNoDisplay PROPERTIES LABELS app TIMEOUT 60)
    # The window remembers its recent studies in the config folder: the tests' own.
    set_tests_properties(App.WindowShowsTheSampleAndQuits App.WindowIsSharpOnHiDpi
                         PROPERTIES ENVIRONMENT XDG_CONFIG_HOME=${CV_TEST_OUTPUT}/config)
    # cmake --install into a temporary prefix and the Debian package, run from where they land.
    add_test(NAME Install.PrefixAndDebianPackage
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR})
    set_tests_properties(Install.PrefixAndDebianPackage PROPERTIES LABELS install TIMEOUT 600)
endif()

# The layers (docs/ARCHITECTURE.md): every include of its own layer, one below or a library the
# layer links; and the check itself fails on a planted upward include.
add_test(NAME Layering.Includes COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-layers.sh)
add_test(NAME Layering.CatchesAnUpwardInclude
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/support/layering-catches.sh)
set_tests_properties(Layering.Includes Layering.CatchesAnUpwardInclude PROPERTIES LABELS unit)

add_subdirectory(fuzz)
