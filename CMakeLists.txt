cmake_minimum_required(VERSION 3.25)
# C is enabled because ITK's HDF5 check needs it.
project(ClearView VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CLEARVIEW_WERROR "Treat warnings as errors (on in CI)" OFF)
option(CLEARVIEW_BUILD_TESTS "Build the tests" ON)
option(CLEARVIEW_BUILD_APP "Build the Qt window" ON)
option(CLEARVIEW_FUZZ "Build the libFuzzer targets (clang only; cmake --preset fuzz)" OFF)

add_library(cv_warnings INTERFACE)
# -Wno-restrict: GCC 12 reports a false -Wrestrict inside libstdc++ for "literal" + std::string at
# -O3 (GCC bug 105651), which would fail -Werror builds on correct code.
target_compile_options(cv_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wno-restrict
                       $<$<BOOL:${CLEARVIEW_WERROR}>:-Werror>)

find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(PNG REQUIRED)
find_package(nlohmann_json REQUIRED)

# The bundled samples and the data shared with the tests (read-only, used in place).
set(CLEARVIEW_SAMPLE_DIR "${CMAKE_SOURCE_DIR}/resources/samples")
set(CLEARVIEW_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

include(cmake/Layers.cmake)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(segmentation)
add_subdirectory(render)
add_subdirectory(app)
option(CLEARVIEW_BUILD_BENCH "Build the benchmark and its VTK peer" ON)
if(CLEARVIEW_BUILD_BENCH)
    add_subdirectory(bench)
endif()
include(cmake/Install.cmake)
if(CLEARVIEW_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
