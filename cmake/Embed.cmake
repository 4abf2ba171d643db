# cv_embed(out function base files [header]): a custom command that writes `out`, a C++ file
# embedding `files` (paths relative to `base`) as the clearview::embedded::Table returned by
# clearview::embedded::<function>() (cmake/EmbedFiles.cmake). `header` declares that function
# (default render/Embedded.h).
function(cv_embed out function base files)
    set(header render/Embedded.h)
    if(ARGC GREATER 4)
        set(header ${ARGV4})
    endif()
    set(deps "")
    foreach(f IN LISTS files)
        list(APPEND deps "${base}/${f}")
    endforeach()
    add_custom_command(OUTPUT ${out}
        COMMAND ${CMAKE_COMMAND} -DOUTPUT=${out} -DFUNCTION=${function} -DBASE=${base}
                "-DFILES=${files}" -DHEADER=${header} -P ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
        DEPENDS ${deps} ${CMAKE_SOURCE_DIR}/cmake/EmbedFiles.cmake
        COMMENT "Embedding ${function}" VERBATIM)
endfunction()
