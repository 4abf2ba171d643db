# Starts the real clearview window on the bundled sample under Xvfb, saves its first frame and
# quits; the test fails unless the window exits 0 and the image shows more than a background.
#   cmake -DAPP=... -DOUT=... -DXVFB_RUN=... -P WindowScreenshot.cmake
file(REMOVE "${OUT}")
execute_process(COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" ${APP} --screenshot ${OUT}
                RESULT_VARIABLE rc TIMEOUT 120)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "clearview exited with ${rc}")
endif()
if(NOT EXISTS "${OUT}")
    message(FATAL_ERROR "clearview wrote no screenshot")
endif()
file(SIZE "${OUT}" bytes)
# An empty dark viewport compresses to a few kB; the rendered head is far larger.
if(bytes LESS 40000)
    message(FATAL_ERROR "the screenshot (${bytes} bytes) looks empty")
endif()
message(STATUS "screenshot ${OUT}: ${bytes} bytes")
