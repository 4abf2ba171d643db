#include "ShownWindow.h"

#include <gtest/gtest.h>

#include <QTest>

#include "app/gui/Viewport.h"

namespace clearview::app {

void showMainWindow(std::unique_ptr<MainWindow>& window, QSize size) {
    window = std::make_unique<MainWindow>();
    window->resize(size);
    window->show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(window.get()));
    const QString noGl = window->viewport()->graphicsError();
    if (!noGl.isEmpty())
        GTEST_SKIP() << "no OpenGL 4.5 in the window: " << noGl.toStdString();
}

}  // namespace clearview::app
