// main() of the test programs (those without a window; the window's have
// tests/app/GuiTestMain.cpp): render set up as the programs set it (app/common/RenderSetup.h: the
// program cache the test presets name in CLEARVIEW_PROGRAM_CACHE, render's diagnostics on stderr),
// then GoogleTest.
#include <gtest/gtest.h>

#include "app/common/RenderSetup.h"

int main(int argc, char** argv) {
    clearview::app::setUpRender();
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
