#include "app/gui/ProximityReadout.h"

#include <string>
#include <utility>
#include <vector>

namespace clearview::app {

ProximityReadout::ProximityReadout(QObject* context,
                                   std::function<std::shared_ptr<const Study>()> study,
                                   std::function<const render::ViewSettings&()> settings,
                                   std::function<const DistanceFields&()> distances,
                                   std::function<void(const QString&)> report)
    : study_(std::move(study)),
      settings_(std::move(settings)),
      distances_(std::move(distances)),
      report_(std::move(report)),
      task_(context, {.done =
                          [this](Result&& r) {
                              cache_ = std::move(r.cache);
                              report_(r.closest ? QString("closest in hotspot: %1 %2")
                                                      .arg(QString::fromStdString(r.closest->focus),
                                                           QString::fromStdString(distanceText(
                                                               r.closest->mm, r.stepMm)))
                                                : QString());
                              if (settings_().focusPoint != at_)
                                  rest_.start();  // it moved meanwhile
                          },
                      .failed = [this](const QString&) { report_({}); }}) {
    rest_.setSingleShot(true);
    rest_.setInterval(150);  // once the hotspot rests
    QObject::connect(&rest_, &QTimer::timeout, context, [this] { start(); });
}

void ProximityReadout::reset() {
    task_.abandon();
    cache_ = {};
    report_({});  // what it said was of the study replaced
}

void ProximityReadout::start() {
    const std::shared_ptr<const Study> study = study_();
    const render::ViewSettings& s = settings_();
    if (task_.isRunning()) {
        rest_.start();  // once the running one is done
        return;
    }
    if (!study || !s.hasFocusPoint)
        return;
    std::vector<std::pair<std::string, std::shared_ptr<const seg::SignedDistanceField>>> fields;
    for (const render::Layer& l : s.layers) {
        const auto it = distances_().find(l.key());
        if (l.role == render::LayerRole::Focus && it != distances_().end())
            fields.emplace_back(l.name, it->second);
    }
    if (fields.empty()) {
        report_({});
        return;
    }
    at_ = s.focusPoint;
    task_.start([study, s, fields, cache = cache_]() mutable {
        Result r;
        r.stepMm = distanceStepMm(study->volume.grid);
        std::vector<std::pair<std::string, const seg::SignedDistanceField*>> refs;
        refs.reserve(fields.size());
        for (const auto& [name, f] : fields)
            refs.emplace_back(name, f.get());
        r.closest = closestFocusInHotspot(*study, s, refs, &cache);
        r.cache = std::move(cache);
        return r;
    });
}

}  // namespace clearview::app
