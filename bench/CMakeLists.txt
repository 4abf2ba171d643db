# Benchmarks print figures; they are not tests. scripts/bench.sh runs both and prints the ratios.
add_library(cv_bench_volume STATIC BenchVolume.cpp)
target_link_libraries(cv_bench_volume PUBLIC cv_io PRIVATE cv_warnings)
target_compile_definitions(cv_bench_volume PUBLIC CLEARVIEW_SHARED_DATA="${CLEARVIEW_SHARED_DATA}")
find_package(DCMTK REQUIRED CONFIG)
add_library(cv_bench_series STATIC BenchSeries.cpp)
target_link_libraries(cv_bench_series PUBLIC DCMTK::dcmdata PRIVATE cv_core cv_warnings)

add_executable(clearview-bench clearview_bench.cpp)
target_link_libraries(clearview-bench PRIVATE cv_bench_volume cv_appcommon cv_render cv_seg nlohmann_json::nlohmann_json cv_warnings)

# Loading a DICOM series against a plain ITK series reader (ITK and DCMTK directly, as the peer).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKIOImageBase ITKIOGDCM)
add_executable(clearview-load-bench load_bench.cpp)
target_include_directories(clearview-load-bench SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(clearview-load-bench PRIVATE cv_bench_volume cv_bench_series ${ITK_LIBRARIES}
                      nlohmann_json::nlohmann_json cv_warnings)

# The first image phase by phase, cold and on a second start, and the window's start:
# clearview-render and clearview run as child processes (scripts/bench-first-image.sh).
add_executable(clearview-first-image-bench first_image_bench.cpp)
target_link_libraries(clearview-first-image-bench PRIVATE cv_bench_volume cv_bench_series
                      nlohmann_json::nlohmann_json cv_warnings)
add_dependencies(clearview-first-image-bench clearview-render)

# The peer: VTK's GPU ray-caster (non-Qt modules only).
find_package(VTK COMPONENTS CommonCore CommonDataModel RenderingCore RenderingOpenGL2 RenderingVolume
             RenderingVolumeOpenGL2 OPTIONAL_COMPONENTS RenderingUI IOImage)
if(TARGET VTK::RenderingVolumeOpenGL2)
    add_executable(vtk-peer vtk_peer.cpp)
    target_link_libraries(vtk-peer PRIVATE cv_bench_volume cv_render VTK::CommonCore VTK::CommonDataModel VTK::RenderingCore
                          VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2
                          nlohmann_json::nlohmann_json)
    vtk_module_autoinit(TARGETS vtk-peer MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
endif()
# The first-image peer: VTK reading one MetaImage file and drawing it once (first_image_bench).
if(TARGET VTK::RenderingVolumeOpenGL2 AND TARGET VTK::IOImage)
    add_executable(vtk-first-image vtk_first_image.cpp)
    target_link_libraries(vtk-first-image PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOImage
                          VTK::RenderingCore VTK::RenderingOpenGL2 VTK::RenderingVolume
                          VTK::RenderingVolumeOpenGL2)
    vtk_module_autoinit(TARGETS vtk-first-image MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
    add_dependencies(clearview-first-image-bench vtk-first-image)
endif()

# A 512x512x3000 series rendered by the CLI, its peak memory against the budget.
add_executable(clearview-large-bench large_bench.cpp)
target_link_libraries(clearview-large-bench PRIVATE cv_bench_series cv_core nlohmann_json::nlohmann_json cv_warnings)
target_compile_definitions(clearview-large-bench PRIVATE CLEARVIEW_SHARED_DATA="${CLEARVIEW_SHARED_DATA}")

# Annotated exports at 2000x1500 and 4000x3000, tile by tile, phase by phase.
add_executable(clearview-export-bench export_bench.cpp)
target_link_libraries(clearview-export-bench PRIVATE cv_appcommon cv_render nlohmann_json::nlohmann_json cv_warnings)

# Segment preparation beside ITK's own filters on the same crops, and ten segments of a
# 512x512x600 map beside one (scripts/bench-segments.sh).
find_package(ITK 5.2 REQUIRED COMPONENTS ITKCommon ITKSmoothing ITKDistanceMap)
add_executable(clearview-segment-bench segment_bench.cpp)
target_include_directories(clearview-segment-bench SYSTEM PRIVATE ${ITK_INCLUDE_DIRS})
target_link_libraries(clearview-segment-bench PRIVATE cv_bench_volume cv_seg ${ITK_LIBRARIES}
                      nlohmann_json::nlohmann_json cv_warnings)
target_compile_definitions(clearview-segment-bench PRIVATE CLEARVIEW_SAMPLE_DIR="${CLEARVIEW_SAMPLE_DIR}")

# The Segment Editor's core on a 512x512x600 CT: a threshold preview, growing from a seed, undo
# and its memory (scripts/bench-segment-editing.sh).
add_executable(clearview-segment-edit-bench segment_edit_bench.cpp)
target_link_libraries(clearview-segment-edit-bench PRIVATE cv_bench_volume cv_seg nlohmann_json::nlohmann_json
                      cv_warnings)

# The window itself, its 3D view 1400x900, dragged and hovered as a user does on the 512^3 CT and
# the abdomen sample: frame times, resolution scale, the full frame after the release
# (scripts/bench-window.sh, under Xvfb without a display).
add_executable(clearview-window-bench window_bench.cpp)
target_link_libraries(clearview-window-bench PRIVATE cv_bench_volume cv_gui nlohmann_json::nlohmann_json
                      cv_warnings)
