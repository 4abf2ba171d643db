// The window under Xvfb (as tests/app/GuiTest.cpp): File > Export Image shows a progress bar that
// moves tile by tile, and its Cancel stops the export and leaves no file, whole or partial.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDir>
#include <QFile>
#include <QProgressDialog>
#include <QTest>
#include <QTimer>

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "ExportWindowTest.h"
#include "GuiTestMain.h"
#include "app/common/PngFile.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace clearview::app {
namespace {

class ExportGuiTest : public ExportWindowTest {};

TEST_F(ExportGuiTest, ProgressMovesTileByTileAndTheImageIsWritten) {
    watch(0);
    const QString path = dir + "/export.png";
    ASSERT_TRUE(window->exportImage(path, 2000, 1500, false, {true, true, false}))
        << window->lastError().toStdString();
    const render::RgbaImage img = readPng(path.toStdString());
    EXPECT_EQ(img.width, 2000);
    EXPECT_EQ(img.height, 1500);
    // 4 x 3 tiles of 512 pixels: the bar moves between them, never backwards.
    EXPECT_GE(values.size(), 4u);
    EXPECT_TRUE(std::is_sorted(values.begin(), values.end()));
    EXPECT_TRUE(window->viewport()->hasRenderedVolume());
}

TEST_F(ExportGuiTest, CancelLeavesNoFile) {
    watch(3);
    const QString path = dir + "/cancelled.png";
    EXPECT_FALSE(window->exportImage(path, 4000, 3000, false, {true, true, false}));
    EXPECT_FALSE(QFile::exists(path));
    EXPECT_TRUE(QDir(dir).entryList(QDir::Files | QDir::Hidden).isEmpty())
        << "no temporary left: "
        << QDir(dir).entryList(QDir::Files | QDir::Hidden).join(" ").toStdString();
    ASSERT_GE(values.size(), 3u);
    EXPECT_LT(values.back(), 950) << "cancelled while the tiles were rendered";
    // The window goes on drawing its own view, and a later export works.
    EXPECT_TRUE(QTest::qWaitFor([&] { return window->viewport()->hasRenderedVolume(); }, kWaitMs));
    EXPECT_TRUE(window->exportImage(path, 400, 300, false));
    EXPECT_TRUE(QFile::exists(path));
}

}  // namespace
}  // namespace clearview::app
