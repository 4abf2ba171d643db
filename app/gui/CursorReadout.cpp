#include "app/gui/CursorReadout.h"

#include <cmath>

namespace cv::app {

CursorReadout describeProbe(const render::PixelProbe& probe,
                            const std::vector<render::Layer>& shown, const Volume& ct,
                            const DistanceFields& distances) {
    CursorReadout out;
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
                       .arg(inside ? QString(", %1 HU").arg(std::lround(hu)) : QString());
        // From a context surface: the exact distance to each focus segment, in any direction.
        if (shown[i].role == render::LayerRole::Context)
            for (const render::Layer& l : shown) {
                const auto it = distances.find(l.key());
                if (l.role != render::LayerRole::Focus || it == distances.end())
                    continue;
                if (const auto d = it->second->at(p)) {
                    const QString figure = QString("nearest %1 %2 mm")
                                               .arg(QString::fromStdString(l.name))
                                               .arg(*d, 0, 'f', 1);
                    out.text += "   " + figure;
                    if (out.note.isEmpty())
                        out.note = figure;
                }
            }
        break;
    }
    if (probe.normalDistanceMm)
        out.text += QString("   focus %1 mm beneath (along the normal)")
                        .arg(*probe.normalDistanceMm, 0, 'f', 1);
    if (probe.viewDistanceMm)
        out.text += QString("   %1 mm behind along the view").arg(*probe.viewDistanceMm, 0, 'f', 1);
    if (out.note.isEmpty() && probe.normalDistanceMm)
        out.note = QString("%1 mm to the focus").arg(*probe.normalDistanceMm, 0, 'f', 1);
    return out;
}

}  // namespace cv::app
