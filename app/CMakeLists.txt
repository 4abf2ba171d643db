

# The app's embedded resources, its small file formats (transfer functions, PNG images) and what
# it tells render at start (RenderSetup.h): all the GL tests and the test support need of the app (no ITK,
# DCMTK or VTK).
include(${CMAKE_SOURCE_DIR}/cmake/Embed.cmake)
find_package(ZLIB REQUIRED)
set(CV_APP_RESOURCE_FILES transfer-functions/ct-soft-tissue.json transfer-functions/ct-bone.json
    transfer-functions/ct-angio.json presets/skin-bone.json presets/organs.json presets/vessels.json
    segment-colors/anatomy-colors.tsv segment-colors/anatomy-codes.tsv
    segment-colors/totalsegmentator-total.tsv)
cv_embed(${CMAKE_CURRENT_BINARY_DIR}/EmbeddedAppResources.cpp appResources
         ${CMAKE_SOURCE_DIR}/resources "${CV_APP_RESOURCE_FILES}" app/common/Resources.h)
add_library(cv_appresources STATIC common/TransferFunctions.cpp common/PngFile.cpp
            common/RenderSetup.cpp ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedAppResources.cpp)
target_link_libraries(cv_appresources PUBLIC cv_render PRIVATE cv_warnings nlohmann_json::nlohmann_json
                      PNG::PNG)
cv_layer_headers(cv_appresources app/common)

# Annotations' font (FreeType) and orbit movies (FFmpeg's libraries): Debian's libfreetype-dev,
# libavcodec-dev, libavformat-dev, libswscale-dev.
find_package(Freetype REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CV_FFMPEG REQUIRED IMPORTED_TARGET GLOBAL libavformat libavcodec libswscale libavutil)

# Shared by the window and the CLI: opening studies, the --info report, output rules.
add_library(cv_appcommon STATIC common/Study.cpp common/InfoReport.cpp common/OutputPolicy.cpp
            common/LayerData.cpp common/Session.cpp common/Export.cpp common/CaptureSeries.cpp common/Presets.cpp common/Proximity.cpp
            common/SlicePlane.cpp common/SliceImage.cpp common/Annotations.cpp common/SettingsSchema.cpp common/ClosestApproach.cpp
            common/StudyDefaults.cpp common/SegmentSurface.cpp common/Archive.cpp
            common/TextFont.cpp common/Movie.cpp common/Measurement.cpp common/SegmentColors.cpp
            common/SegmentSidecar.cpp common/MadeSegments.cpp common/SegmentRecipe.cpp common/SegmentExport.cpp
            common/MovingResolution.cpp)
target_link_libraries(cv_appcommon PUBLIC cv_io cv_net cv_seg cv_render cv_appresources nlohmann_json::nlohmann_json
                      PRIVATE cv_warnings Freetype::Freetype PkgConfig::CV_FFMPEG ZLIB::ZLIB)
target_compile_definitions(cv_appcommon PRIVATE CLEARVIEW_SAMPLE_DIR="${CLEARVIEW_SAMPLE_DIR}")
cv_layer_headers(cv_appcommon app/common)

add_library(cv_cli STATIC cli/CliOptions.cpp cli/Batch.cpp cli/ArchiveCommands.cpp)
target_link_libraries(cv_cli PUBLIC cv_appcommon cv_render PRIVATE cv_warnings)
cv_layer_headers(cv_cli app/cli)

add_executable(clearview-render cli/main.cpp)
target_link_libraries(clearview-render PRIVATE cv_cli cv_render cv_warnings)

if(CLEARVIEW_BUILD_APP)
    add_subdirectory(gui)
endif()
