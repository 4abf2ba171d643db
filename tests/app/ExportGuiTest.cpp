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

#include "GuiTestMain.h"
#include "app/common/PngFile.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace cv::app {
namespace {

class ExportGuiTest : public ::testing::Test {
  protected:
    void SetUp() override {
        window = std::make_unique<MainWindow>();
        window->resize(900, 650);
        window->show();
        ASSERT_TRUE(QTest::qWaitForWindowExposed(window.get()));
        if (!window->viewport()->graphicsError().isEmpty())
            GTEST_SKIP() << "no OpenGL 4.5 in the window: "
                         << window->viewport()->graphicsError().toStdString();
        window->openStudy(StudyRequest{"", "", "", "", "", "head"});
        ASSERT_TRUE(waitFor([&] {
            return window->study() && window->viewport()->hasRenderedVolume();
        })) << window->lastError().toStdString();
        dir = QDir::tempPath() + "/cv-export-gui-" + QString::number(getpid());
        QDir().mkpath(dir);
    }
    void TearDown() override { std::filesystem::remove_all(dir.toStdString()); }

    // Watches the progress dialog while an export runs: the values it shows, and (when
    // `cancelAt` > 0) presses Cancel once it has shown that many values.
    void watch(int cancelAt) {
        auto* timer = new QTimer(window.get());
        timer->setInterval(5);
        QObject::connect(timer, &QTimer::timeout, window.get(), [this, cancelAt, timer] {
            for (QProgressDialog* p : window->findChildren<QProgressDialog*>()) {
                if (p->isVisible() && (values.empty() || values.back() != p->value()))
                    values.push_back(p->value());
                if (cancelAt > 0 && int(values.size()) >= cancelAt) {
                    p->cancel();
                    timer->stop();
                }
            }
        });
        timer->start();
    }

    std::unique_ptr<MainWindow> window;
    QString dir;
    std::vector<int> values;
};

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
    EXPECT_TRUE(waitFor([&] { return window->viewport()->hasRenderedVolume(); }));
    EXPECT_TRUE(window->exportImage(path, 400, 300, false));
    EXPECT_TRUE(QFile::exists(path));
}

}  // namespace
}  // namespace cv::app
