// What the window's test programs share (tests/app/GuiTestMain.cpp is their main()).
#pragma once

#include <QElapsedTimer>
#include <QTest>

#include <functional>

#include "io/data/Volume.h"
#include "render/ViewSettings.h"

namespace cv::app {

// Runs the event loop until done() or ms have passed; done()'s last answer.
inline bool waitFor(const std::function<bool()>& done, int ms = 60000) {
    QElapsedTimer t;
    t.start();
    while (!done() && t.elapsed() < ms)
        QTest::qWait(20);
    return done();
}

// `s` with the hotspot wide open at the volume's centre and no context weight in it, so that every
// focus layer shows through the skin.
inline render::ViewSettings wideOpenHotspot(render::ViewSettings s, const Volume& volume) {
    s.hasFocusPoint = true;
    s.focusPoint = volume.grid.centerLps();
    s.radiusMm = 400;
    s.contextWeight = 0;
    return s;
}

}  // namespace cv::app
