// What the window's test programs share (tests/app/GuiTestMain.cpp is their main()).
#pragma once

#include <QTest>

#include "core/Volume.h"
#include "render/ViewSettings.h"

namespace clearview::app {

// How long QTest::qWaitFor waits for the window by default: a frame of llvmpipe under Xvfb on a
// loaded 2-core machine can take seconds, and only a hang should fail a test.
inline constexpr int kWaitMs = 60000;

// `s` with the hotspot wide open at the volume's centre and no context weight in it, so that every
// focus layer shows through the skin.
inline render::ViewSettings wideOpenHotspot(render::ViewSettings s, const Volume& volume) {
    s.hasFocusPoint = true;
    s.focusPoint = volume.grid.centerLps();
    s.radiusMm = 400;
    s.contextWeight = 0;
    return s;
}

}  // namespace clearview::app
