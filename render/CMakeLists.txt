# cv_render: OpenGL 4.5 core through libepoxy. Links our data types only: no Qt, ITK, DCMTK or VTK.
file(GLOB_RECURSE CV_SHADER_FILES RELATIVE ${CMAKE_SOURCE_DIR}/shaders CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag
     ${CMAKE_SOURCE_DIR}/shaders/*.comp ${CMAKE_SOURCE_DIR}/shaders/*.glsl)
set(CV_RESOURCE_FILES luts/skin.png luts/bone.png transfer-functions/ct-soft-tissue.json
    transfer-functions/ct-bone.json transfer-functions/ct-angio.json presets/skin-bone.json
    presets/organs.json presets/vessels.json)

function(cv_embed out function base files)
    set(deps "")
    foreach(f IN LISTS files)
        list(APPEND deps "${base}/${f}")
    endforeach()
    add_custom_command(OUTPUT ${out}
        COMMAND ${CMAKE_COMMAND} -DOUTPUT=${out} -DFUNCTION=${function} -DBASE=${base}
                "-DFILES=${files}" -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
        DEPENDS ${deps} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
        COMMENT "Embedding ${function}" VERBATIM)
endfunction()
cv_embed(${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp shaders ${CMAKE_SOURCE_DIR}/shaders
         "${CV_SHADER_FILES}")
cv_embed(${CMAKE_CURRENT_BINARY_DIR}/EmbeddedResources.cpp resources ${CMAKE_SOURCE_DIR}/resources
         "${CV_RESOURCE_FILES}")

add_library(cv_render STATIC
    Camera.cpp Clipping.cpp Luts.cpp OffscreenTarget.cpp PngImage.cpp Renderer.cpp Stages.cpp ViewSettings.cpp
    TransferFunction.cpp VolumeTexture.cpp gl/HeadlessContext.cpp gl/ShaderProgram.cpp
    passes/FullscreenPass.cpp passes/LayerPlan.cpp reference/ReferenceRenderer.cpp
    passes/LayerTargets.cpp passes/Passes.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedResources.cpp)
target_link_libraries(cv_render PUBLIC cv_data PkgConfig::EPOXY PRIVATE cv_warnings PNG::PNG
                      nlohmann_json::nlohmann_json)
