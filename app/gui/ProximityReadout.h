// Within the hotspot, the closest the context surface comes to a focus segment, worked out on a
// worker thread once the hotspot has rested for a moment ("" when there is none to give).
#pragma once

#include <QObject>
#include <QString>
#include <QTimer>

#include <functional>
#include <memory>
#include <optional>

#include "app/common/Proximity.h"
#include "app/common/Study.h"
#include "app/gui/BackgroundTask.h"
#include "app/gui/CursorReadout.h"
#include "render/ViewSettings.h"

namespace clearview::app {

class ProximityReadout {
  public:
    // The study, settings and distance fields are read when the hotspot has rested; `report`
    // gets the figure.
    ProximityReadout(QObject* context, std::function<std::shared_ptr<const Study>()> study,
                     std::function<const render::ViewSettings&()> settings,
                     std::function<const DistanceFields&()> distances,
                     std::function<void(const QString&)> report);

    // The hotspot, its radius or the layers changed (or new distance fields are ready).
    void changed() { rest_.start(); }
    // Another study: a figure still being worked out for the previous one is dropped.
    void reset();

  private:
    struct Result {
        std::optional<HotspotProximity> closest;
        double stepMm = 0.1;  // how finely it is printed (distanceStepMm)
        ProximityCache cache;
    };
    void start();

    std::function<std::shared_ptr<const Study>()> study_;
    std::function<const render::ViewSettings&()> settings_;
    std::function<const DistanceFields&()> distances_;
    std::function<void(const QString&)> report_;
    QTimer rest_;
    ProximityCache cache_;
    Vec3 at_;
    BackgroundTask<Result> task_;
};

}  // namespace clearview::app
