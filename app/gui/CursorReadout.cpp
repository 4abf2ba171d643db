#include "app/gui/CursorReadout.h"

#include <cmath>

#include "app/common/Proximity.h"

namespace clearview::app {

CursorReadout describeProbe(const render::PixelProbe& probe, const render::ViewSettings& view,
                            const Volume& ct, const DistanceFields& distances) {
    const std::vector<render::Layer>& shown = view.layers;
    CursorReadout out;
    const double step = distanceStepMm(ct.grid);
    auto mm = [step](double d) { return QString::fromStdString(distanceText(d, step)); };
    for (std::size_t i = 0; i < probe.layers.size() && i < shown.size(); ++i) {
        if (!probe.layers[i].hit)
            continue;
        const Vec3 p = probe.layers[i].lps;
        double hu = 0;
        const bool inside = sampleTrilinear(ct.grid, ct.voxels, ct.grid.lpsToIndex(p), hu);
        out.text = QString("%1 surface at L %2  P %3  S %4 mm%5")
                       .arg(render::toString(shown[i].role))
                       .arg(p.x, 0, 'f', 1)
                       .arg(p.y, 0, 'f', 1)
                       .arg(p.z, 0, 'f', 1)
                       .arg(inside ? QString(showsHounsfield(ct) ? ", %1 HU" : ", value %1")
                                         .arg(std::lround(hu))
                                   : QString());
        // From a context surface: the distance to each focus segment in any direction, the one
        // every proximity figure gives (app/common/Proximity.h).
        if (shown[i].role == render::LayerRole::Context)
            for (const render::Layer& l : shown) {
                const auto it = distances.find(l.key());
                if (l.role != render::LayerRole::Focus || it == distances.end())
                    continue;
                if (const auto d = distanceToSegment(*it->second, p)) {
                    const QString figure =
                        QString("nearest %1 %2").arg(QString::fromStdString(l.name), mm(*d));
                    out.text += "   " + figure;
                    if (out.note.isEmpty())
                        out.note = figure;
                }
            }
        break;
    }
    if (probe.normalDistanceMm)
        out.text +=
            QString("   focus %1 beneath (along the normal)").arg(mm(*probe.normalDistanceMm));
    // Distance importance clears the context only where the focus lies within the scale.
    if (view.importance == render::ImportanceMode::Distance && probe.normalDistanceMm &&
        *probe.normalDistanceMm > view.distanceScaleMm)
        out.text += QString("   beyond the distance scale of %1: the context stays shut here")
                        .arg(mm(view.distanceScaleMm));
    if (probe.viewDistanceMm)
        out.text += QString("   %1 behind along the view").arg(mm(*probe.viewDistanceMm));
    if (out.note.isEmpty() && probe.normalDistanceMm)
        out.note = QString("%1 to the focus").arg(mm(*probe.normalDistanceMm));
    return out;
}

}  // namespace clearview::app
