# What `cmake --install` puts where, and the Debian package CPack makes of it:
#   bin/clearview, bin/clearview-render
#   share/clearview/samples/        the bundled sample CTs with their licences (found relative to
#                                   the programs: app/common/Study.cpp samplesFolder())
#   share/applications/clearview.desktop, share/icons/hicolor/128x128/apps/clearview.png
#   share/man/man1/clearview-render.1 (made from the program's --help), clearview.1
#   share/doc/clearview/            README, LICENSE and the licences of what is bundled
# Shaders, presets and transfer functions are built into the programs; nothing else is read.
include(GNUInstallDirs)

install(TARGETS clearview-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET clearview)
    install(TARGETS clearview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    install(FILES ${CMAKE_SOURCE_DIR}/resources/desktop/clearview.desktop
            DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
    install(FILES ${CMAKE_SOURCE_DIR}/resources/desktop/clearview.png
            DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/128x128/apps)
    install(FILES ${CMAKE_SOURCE_DIR}/resources/desktop/clearview.1
            DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
endif()
install(DIRECTORY ${CLEARVIEW_SAMPLE_DIR}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/clearview/samples)
install(FILES ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/LICENSE
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clearview)
install(FILES ${CLEARVIEW_SAMPLE_DIR}/head/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clearview
        RENAME LICENSE-sample-head)
install(FILES ${CLEARVIEW_SAMPLE_DIR}/abdomen/LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clearview
        RENAME LICENSE-sample-abdomen)
# The anatomical colour table embedded in the binaries (app/common/SegmentColors.h).
install(FILES ${CMAKE_SOURCE_DIR}/resources/segment-colors/LICENSE-SlicerTotalSegmentator
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clearview RENAME LICENSE-segment-colors)
install(FILES ${CMAKE_SOURCE_DIR}/resources/segment-colors/LICENSE-TotalSegmentator
        DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/clearview)

set(CV_MANPAGE ${CMAKE_BINARY_DIR}/clearview-render.1)
add_custom_command(OUTPUT ${CV_MANPAGE}
                   COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:clearview-render>
                           -DVERSION=${PROJECT_VERSION} -DOUT=${CV_MANPAGE}
                           -P ${CMAKE_SOURCE_DIR}/cmake/ManPage.cmake
                   DEPENDS clearview-render ${CMAKE_SOURCE_DIR}/cmake/ManPage.cmake
                   COMMENT "clearview-render(1) from its --help")
add_custom_target(cv_manpage ALL DEPENDS ${CV_MANPAGE})
install(FILES ${CV_MANPAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)

# cpack -G DEB in the build folder: clearview_<version>_<arch>.deb. Its dependencies are the
# shared libraries the programs link (dpkg-shlibdeps), so it installs on Debian 12 with apt.
set(CPACK_PACKAGE_NAME clearview)
set(CPACK_PACKAGE_VENDOR "ClearView")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "CT focus+context viewer: a hotspot clears the skin over bone and organs")
set(CPACK_PACKAGE_DESCRIPTION
    "ClearView shows a CT study (DICOM, NIfTI, NRRD) and its segmentations as surfaces, and
clears the context (the skin) inside a hotspot under the cursor so that the focus (bone, an organ,
a tumour) shows, keeping the context's curvature, silhouettes and proximity. It measures the
distance between structures, exports report images and DICOM Secondary Captures, and renders
headless from the command line (clearview-render) without a GPU.")
set(CPACK_PACKAGE_CONTACT "ClearView developers <clearview@localhost>")
set(CPACK_PACKAGE_INSTALL_DIRECTORY /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Mesa's drivers are loaded at run time (EGL, llvmpipe), not linked: dpkg-shlibdeps cannot see them;
# nor the annotations' font (app/common/TextFont.h).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libegl-mesa0, libgl1-mesa-dri, libglx-mesa0, fonts-dejavu-core")
set(CPACK_STRIP_FILES ON)
include(CPack)
