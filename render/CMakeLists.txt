# cv_render: OpenGL 4.5 core through libepoxy. Links our data types only: no Qt, ITK, DCMTK or VTK.
file(GLOB_RECURSE CV_SHADER_FILES RELATIVE ${CMAKE_SOURCE_DIR}/shaders CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag
     ${CMAKE_SOURCE_DIR}/shaders/*.comp ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
# What render draws with: the skin and bone LUTs. Presets and transfer functions are the app's.
set(CV_RESOURCE_FILES luts/skin.png luts/bone.png)

include(${CMAKE_SOURCE_DIR}/cmake/Embed.cmake)
cv_embed(${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp shaders ${CMAKE_SOURCE_DIR}/shaders
         "${CV_SHADER_FILES}")
cv_embed(${CMAKE_CURRENT_BINARY_DIR}/EmbeddedResources.cpp resources ${CMAKE_SOURCE_DIR}/resources
         "${CV_RESOURCE_FILES}")

# The CPU reference renderer (the tests' oracle) is not here: tests/reference, test-only.
add_library(cv_render STATIC
    Camera.cpp Clipping.cpp DataKey.cpp Diagnostics.cpp Luts.cpp OffscreenTarget.cpp PngImage.cpp Renderer.cpp Stages.cpp
    ViewSettings.cpp TransferFunction.cpp VolumeTexture.cpp gl/HeadlessContext.cpp gl/ShaderProgram.cpp
    gl/ProgramCache.cpp RendererStartup.cpp
    passes/FullscreenPass.cpp passes/LayerPlan.cpp passes/LayerTargets.cpp passes/Passes.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedResources.cpp)
target_link_libraries(cv_render PUBLIC cv_core PkgConfig::EPOXY PRIVATE cv_warnings PNG::PNG)
cv_layer_headers(cv_render render)
