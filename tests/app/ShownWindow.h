// The main window as the window tests start from (tests/app/*GuiTest.cpp): made, sized, shown and
// exposed under the test's X server.
#pragma once

#include <QSize>

#include <memory>

#include "app/gui/MainWindow.h"

namespace clearview::app {

// Sets `window` to a new main window of `size`, shown and exposed. Fails the test when the window
// is never exposed, and marks it skipped when the window has no OpenGL 4.5 (llvmpipe gives it
// here); a caller that goes on after this call returns first when IsSkipped() or
// HasFatalFailure().
void showMainWindow(std::unique_ptr<MainWindow>& window, QSize size = QSize(900, 650));

}  // namespace clearview::app
