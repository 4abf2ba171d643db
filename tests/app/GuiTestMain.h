// What the window's test programs share (tests/app/GuiTestMain.cpp is their main()).
#pragma once

#include <QElapsedTimer>
#include <QTest>

#include <functional>

namespace cv::app {

// Runs the event loop until done() or ms have passed; done()'s last answer.
inline bool waitFor(const std::function<bool()>& done, int ms = 60000) {
    QElapsedTimer t;
    t.start();
    while (!done() && t.elapsed() < ms)
        QTest::qWait(20);
    return done();
}

}  // namespace cv::app
