// The window under Xvfb with the bundled head shown, for the tests of its exports
// (tests/app/ExportGuiTest.cpp, ReportGuiTest.cpp): a scratch folder, and a watch on the export's
// progress dialog that records the values it shows and can press Cancel.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <QDir>
#include <QProgressDialog>
#include <QTest>
#include <QTimer>

#include <filesystem>
#include <memory>
#include <vector>

#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace clearview::app {

class ExportWindowTest : public ::testing::Test {
  protected:
    void SetUp() override {
        showMainWindow(window);
        if (IsSkipped() || HasFatalFailure())
            return;
        window->openStudy(StudyRequest{"", "", "", "", "", "head"});
        ASSERT_TRUE(QTest::qWaitFor(
            [&] { return window->study() && window->viewport()->hasRenderedVolume(); }, kWaitMs))
            << window->lastError().toStdString();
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

}  // namespace clearview::app
