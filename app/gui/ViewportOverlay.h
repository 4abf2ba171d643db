// What the viewport paints over the rendered frame: the patient's directions at the edges,
// whether the hotspot is pinned, the distance beside the cursor, the closest approach and the
// ruler. Painting only: the viewport decides what is shown.
#pragma once

#include <QPoint>
#include <QRect>
#include <QString>

#include <optional>
#include <vector>

#include "app/common/ClosestApproach.h"
#include "render/Camera.h"

class QPainter;

namespace clearview::app {

struct OverlayContent {
    render::CameraFrame camera;  // for the frame's physical size below
    int width = 0, height = 0;   // physical pixels
    double devicePixelRatio = 1;
    QRect rect;                    // the widget, logical pixels
    bool orientationKnown = true;  // else no letters: the file did not say how the patient lies
    bool hotspotShown = false;
    bool pinned = false;
    QString cursorNote;  // beside the cursor; empty for none
    QPoint cursorAt;
    std::optional<ClosestApproach> closest;  // only while the hotspot stays where it put it
    std::vector<Vec3> ruler;                 // the ruler's ends, LPS mm
    double distanceStepMm = 0.1;             // how finely lengths print (distanceStepMm)
};

void paintOverlay(QPainter& painter, const OverlayContent& c);

}  // namespace clearview::app
