# Starts the real clearview window on the bundled sample under Xvfb, saves its first frame and
# quits; the test fails unless the window exits 0 and the image shows more than a background.
# With -DSCALE=2 it runs the window twice, at QT_SCALE_FACTOR 1 and 2 (HiDPI; the screen leaves the
# window its full 1400x900 at both): the frame must then
# have twice the pixels along each side (the renderer works in physical pixels).
#   cmake -DAPP=... -DOUT=... -DXVFB_RUN=... [-DSCALE=2] -P WindowScreenshot.cmake

function(screenshot out scale)
    file(REMOVE "${out}")
    execute_process(COMMAND ${CMAKE_COMMAND} -E env QT_SCALE_FACTOR=${scale}
                            ${XVFB_RUN} -a -s "-screen 0 3000x2000x24" ${APP} --screenshot ${out}
                    RESULT_VARIABLE rc TIMEOUT 180)
    if(NOT rc EQUAL 0)
        message(FATAL_ERROR "clearview (scale ${scale}) exited with ${rc}")
    endif()
    if(NOT EXISTS "${out}")
        message(FATAL_ERROR "clearview (scale ${scale}) wrote no screenshot")
    endif()
    file(SIZE "${out}" bytes)
    # An empty dark viewport compresses to a few kB; the rendered head is far larger.
    if(bytes LESS 40000)
        message(FATAL_ERROR "the screenshot ${out} (${bytes} bytes) looks empty")
    endif()
    message(STATUS "screenshot ${out}: ${bytes} bytes")
endfunction()

# Width and height from a PNG's IHDR chunk (big-endian, bytes 16..23).
function(png_size file w h)
    file(READ "${file}" hex OFFSET 16 LIMIT 8 HEX)
    string(SUBSTRING "${hex}" 0 8 wh)
    string(SUBSTRING "${hex}" 8 8 hh)
    math(EXPR wd "0x${wh}")
    math(EXPR hd "0x${hh}")
    set(${w} ${wd} PARENT_SCOPE)
    set(${h} ${hd} PARENT_SCOPE)
endfunction()

if(NOT SCALE)
    screenshot("${OUT}" 1)
else()
    string(REPLACE ".png" "-scale1.png" one "${OUT}")
    screenshot("${one}" 1)
    screenshot("${OUT}" ${SCALE})
    png_size("${one}" w1 h1)
    png_size("${OUT}" w2 h2)
    math(EXPR ew "${w1} * ${SCALE}")
    math(EXPR eh "${h1} * ${SCALE}")
    math(EXPR dw "${w2} - ${ew}")
    math(EXPR dh "${h2} - ${eh}")
    if(dw GREATER 2 OR dw LESS -2 OR dh GREATER 2 OR dh LESS -2)
        message(FATAL_ERROR "at scale ${SCALE} the frame is ${w2}x${h2}, expected about ${ew}x${eh} (scale 1: ${w1}x${h1})")
    endif()
    message(STATUS "HiDPI: ${w1}x${h1} at scale 1, ${w2}x${h2} at scale ${SCALE}")
endif()
