#include "app/common/ClosestApproach.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "app/common/LayerData.h"
#include "core/Error.h"
#include "segmentation/LabelOps.h"
#include "segmentation/Scratch.h"
#include "segmentation/SignedDistance.h"

namespace clearview::app {

namespace {

std::vector<int> segmentLabels(const Study& study, const std::string& name) {
    render::ViewSettings one;
    render::Layer layer;
    layer.source = render::LayerSource::Segment;
    layer.name = name;
    one.layers = {layer};
    resolveSegmentLayers(one, study);
    return one.layers[0].segments;
}

void requirePoints(const MeasuredSurface& s, const std::vector<Vec3>& points) {
    if (points.empty())
        throw InputError(
            "closest approach: " + s.name +
            " has no surface inside the scan (only on the cut faces where the scan ends)");
}

// An upper bound on the distance between two point sets, from a couple of thousand of each.
double sampledBound(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    const std::size_t strideA = std::max<std::size_t>(1, a.size() / 2048),
                      strideB = std::max<std::size_t>(1, b.size() / 2048);
    double best2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < a.size(); i += strideA)
        for (std::size_t j = 0; j < b.size(); j += strideB) {
            const Vec3 d = a[i] - b[j];
            best2 = std::min(best2, dot(d, d));
        }
    return std::sqrt(best2);
}

}  // namespace

std::vector<std::string> parseClosestSegments(const std::string& text) {
    std::vector<std::string> names;
    std::stringstream ss(text);
    std::string part;
    while (std::getline(ss, part, ','))
        names.push_back(part);
    if (!text.empty() && text.back() == ',')
        names.emplace_back();
    if (names.empty() || names.size() > 2 ||
        std::any_of(names.begin(), names.end(), [](const auto& n) { return n.empty(); }))
        throw UsageError(
            "--closest: expected SEGMENT or SEGMENT,SEGMENT (e.g. liver or kidney_right,liver), "
            "got \"" +
            text + "\"");
    if (names.size() == 2 && names[0] == names[1])
        throw UsageError("--closest: \"" + names[0] + "\" twice; give two different segments");
    return names;
}

ClosestApproach closestApproach(const Study& study, const render::ViewSettings& settings,
                                const std::vector<std::string>& names, ProximityCache* cache) {
    if (names.empty() || names.size() > 2)
        throw UsageError("closest approach: give one segment (to the context surface) or two");
    if (!study.labels)
        throw InputError("closest approach: segments need a label map (--labels FILE)");
    ProximityCache local;
    ProximityCache& kept = cache ? *cache : local;
    const Grid& vg = study.volume.grid;

    const std::vector<int> labelsA = segmentLabels(study, names[0]);
    const MeasuredSurface a = segmentSurface(study, names[0], labelsA, kept);
    MeasuredSurface b;
    if (names.size() == 2) {
        const std::vector<int> labelsB = segmentLabels(study, names[1]);
        if (labelsB == labelsA)
            throw UsageError("closest approach: " + names[0] + " and " + names[1] +
                             " are the same segment");
        b = segmentSurface(study, names[1], labelsB, kept);
    } else {
        const render::Layer* context = contextSurfaceLayer(settings);
        if (!context)
            throw UsageError(
                "closest approach to the context needs an iso-surface or segment context layer "
                "(e.g. --context iso:-500), or give two segments (e.g. kidney_right,liver)");
        if (context->source == render::LayerSource::Segment) {
            const std::vector<int> labels =
                context->segments.empty() ? segmentLabels(study, context->name) : context->segments;
            if (labels == labelsA)
                throw UsageError("closest approach: " + names[0] +
                                 " is itself the context; give a second segment");
        }
        b = layerSurface(study, *context, kept);
    }
    const std::vector<Vec3> pointsA = surfacePoints(a, vg), pointsB = surfacePoints(b, vg);
    requirePoints(a, pointsA);
    requirePoints(b, pointsB);

    // The distance is the one every readout gives (surfaceGap): the first segment's signed
    // distance field over the other surface's points. Its reach is the readouts' own, so that
    // both read the same values, or farther where the surfaces lie farther apart than that.
    const double maxSpacing = std::max({vg.spacing.x, vg.spacing.y, vg.spacing.z});
    const double reach =
        std::max(seg::kReadoutMarginMm, std::ceil(sampledBound(pointsA, pointsB) + 2 * maxSpacing));
    seg::Scratch scratch;
    const seg::SignedDistanceField field = seg::signedDistance(
        *study.labels, seg::labelExtents(*study.labels), labelsA, *a.field, scratch, reach);
    const std::optional<SurfaceGap> gap = surfaceGap(field, pointsB);
    if (!gap)
        throw InputError("closest approach: no point of " + b.name + " near " + a.name);
    ClosestApproach best;
    best.distanceMm = gap->mm;
    best.lpsA = gap->onSegment;
    best.lpsB = gap->onOther;
    best.stepMm = distanceStepMm(vg);
    best.nameA = a.name;
    best.nameB = b.name;
    best.hotspotLps = names.size() == 1 ? best.lpsB : (best.lpsA + best.lpsB) * 0.5;
    return best;
}

}  // namespace clearview::app
