

# Shared by the window and the CLI: opening studies, the --info report, output rules.
add_library(cv_appcommon STATIC common/Study.cpp common/InfoReport.cpp common/OutputPolicy.cpp
            common/LayerData.cpp common/Session.cpp common/Export.cpp common/Presets.cpp common/Proximity.cpp
            common/SlicePlane.cpp common/Annotations.cpp common/SettingsRanges.cpp common/ClosestApproach.cpp
            common/StudyDefaults.cpp)
target_link_libraries(cv_appcommon PUBLIC cv_io cv_seg cv_render nlohmann_json::nlohmann_json
                      PRIVATE cv_warnings)
target_compile_definitions(cv_appcommon PRIVATE CLEARVIEW_SAMPLE_DIR="${CLEARVIEW_SAMPLE_DIR}")

add_library(cv_cli STATIC cli/CliOptions.cpp)
target_link_libraries(cv_cli PUBLIC cv_appcommon cv_render PRIVATE cv_warnings)

add_executable(clearview-render cli/main.cpp)
target_link_libraries(clearview-render PRIVATE cv_cli cv_render cv_warnings)

if(CLEARVIEW_BUILD_APP)
    add_subdirectory(gui)
endif()
