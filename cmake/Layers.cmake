# Each layer's headers are found only by the targets that link the layer (docs/ARCHITECTURE.md,
# "Layers"). Sources include headers by their path from the top of the tree ("render/Camera.h"),
# so a target cannot publish the top of the tree as its include directory: that would let any
# target include any header. Instead each library publishes a folder of its own in the build tree
# holding one symbolic link, named like its source folder, to that folder: cv_render's
# build/layer-include/cv_render/render -> render/. A file that includes a header of a layer its
# target does not link does not compile; scripts/check-layers.sh (Layering.Includes) says which
# layers may link which.
#
#   cv_layer_headers(TARGET FOLDER)   FOLDER: the layer's folder under the top, e.g. app/common
function(cv_layer_headers target folder)
    set(root "${CMAKE_BINARY_DIR}/layer-include/${target}")
    set(link "${root}/${folder}")
    get_filename_component(parent "${link}" DIRECTORY)
    file(MAKE_DIRECTORY "${parent}")
    if(NOT IS_SYMLINK "${link}")
        file(CREATE_LINK "${CMAKE_SOURCE_DIR}/${folder}" "${link}" SYMBOLIC)
    endif()
    target_include_directories(${target} PUBLIC "${root}")
endfunction()
