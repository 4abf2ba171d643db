// The window under Xvfb (as tests/app/GuiTest.cpp): ticking several segments at once shows each
// one as soon as its surface is ready, not all of them when the last is (nor after the distance
// fields, which come after the surfaces).
#include <gtest/gtest.h>

#include <QApplication>
#include <QElapsedTimer>
#include <QTest>

#include <functional>
#include <iostream>
#include <memory>
#include <vector>

#include "GuiTestMain.h"
#include "ShownWindow.h"
#include "app/gui/MainWindow.h"
#include "app/gui/Viewport.h"

namespace clearview::app {
namespace {

TEST(SegmentReadyGuiTest, EachOrganShowsWhenItsSurfaceIsReady) {
    std::unique_ptr<MainWindow> window;
    showMainWindow(window);
    if (IsSkipped() || HasFatalFailure())
        return;
    Viewport* v = window->viewport();
    window->openStudy(StudyRequest{"", "", "", "", "", "abdomen"});
    ASSERT_TRUE(QTest::qWaitFor([&] { return window->study() && v->hasRenderedVolume(); }, kWaitMs))
        << window->lastError().toStdString();

    // Each hand-over: whether more were still coming, when, and (for the first) the frame then.
    struct Delivery {
        bool moreToCome = false;
        qint64 ms = 0;
    };
    std::vector<Delivery> deliveries;
    QImage firstFrame;
    QElapsedTimer clock;
    QObject::connect(v, &Viewport::segmentsPrepared, window.get(), [&] {
        deliveries.push_back({v->isPreparingSegments(), clock.elapsed()});
        if (deliveries.size() == 1)
            firstFrame = v->grabFramebuffer();  // drawn now, with what has arrived so far
    });
    clock.start();
    ASSERT_TRUE(window->applyPreset("organs"));  // the seven abdominal organs as focus
    // A wide hotspot without context in it, so that every organ shows through the skin.
    v->setSettings(wideOpenHotspot(v->settings(), window->study()->volume));
    std::size_t segmentLayers = 0;
    for (const render::Layer& l : v->settings().layers)
        segmentLayers += l.source == render::LayerSource::Segment ? 1 : 0;
    ASSERT_EQ(segmentLayers, 7u);
    ASSERT_TRUE(v->isPreparingSegments());
    const QImage none = v->grabFramebuffer();  // no hand-over yet: no organ drawn
    ASSERT_TRUE(deliveries.empty());
    ASSERT_TRUE(QTest::qWaitFor([&] { return !v->isPreparingSegments(); }, kWaitMs));
    const qint64 readyMs = clock.elapsed();
    const QImage all = v->grabFramebuffer();
    const qint64 shownMs = clock.elapsed();
    std::cout << "organs: ";
    for (const Delivery& d : deliveries)
        std::cout << d.ms << " ";
    std::cout << "ms handed over; all ready after " << readyMs << " ms, all drawn after " << shownMs
              << " ms\n";

    // One hand-over per organ's surface, the first while the others were still being made, and
    // one more when the last distance field (for the readouts) has come; the first one's frame
    // shows an organ (it differs from the frame before) but not all of them.
    ASSERT_EQ(deliveries.size(), segmentLayers + 1);
    EXPECT_TRUE(deliveries.front().moreToCome);
    EXPECT_FALSE(deliveries.back().moreToCome);
    for (std::size_t i = 1; i < deliveries.size(); ++i)
        EXPECT_LE(deliveries[i - 1].ms, deliveries[i].ms);
    ASSERT_FALSE(firstFrame.isNull());
    EXPECT_NE(firstFrame, none) << "the first organ is drawn as soon as it is ready";
    EXPECT_NE(firstFrame, all) << "the others join it as they come";
    EXPECT_NE(none, all);
    EXPECT_TRUE(window->lastError().isEmpty()) << window->lastError().toStdString();
    EXPECT_EQ(v->settings().layers.size(), 1 + segmentLayers) << "no organ was refused";
}

}  // namespace
}  // namespace clearview::app
