#include "app/common/ClosestApproach.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>

#include "app/common/LayerData.h"
#include "io/data/Error.h"
#include "io/data/Volume.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SignedDistance.h"
#include "segmentation/SmoothedIndicator.h"

namespace cv::app {

namespace {

using Index = std::array<int, 3>;

// The 0.5 level of a smoothed indicator (io/data/Volume.h).
constexpr double kIndicatorHalf = 0.5 * kIndicatorOne;
// How many of the coarse candidates are refined on the surfaces themselves.
constexpr std::size_t kMaxCandidates = 256;

// Whether an LPS point lies inside the scan, off its outermost voxel layer (where the scan ends
// the surfaces are cuts, not the patient's).
struct InsideScan {
    const Grid& grid;
    Mat3 toIndex = inverse(grid.indexToLpsMatrix());
    bool index(const Vec3& p) const {
        for (int a = 0; a < 3; ++a)
            if (!(p[a] >= 1 - 1e-6 && p[a] <= grid.dims[a] - 2 + 1e-6))
                return false;
        return true;
    }
    bool operator()(const Vec3& lps) const { return index(toIndex * (lps - grid.origin)); }
};

// One of the two surfaces: a level of a voxel field (the CT, or a segment's smoothed indicator),
// and the voxels of the volume's grid that lie on it.
struct Surface {
    std::string name;
    std::vector<int> labels;     // a segment's; empty for an iso-surface
    const Volume* ct = nullptr;  // an iso-surface's field: the CT
    Volume indicator;            // a segment's: its smoothed indicator (what the renderer shows)
    double level = kIndicatorHalf;
    std::shared_ptr<const std::vector<bool>> exterior;  // an iso-surface: the air around the body
    std::vector<Index> voxels;                          // on the surface, inside the scan
    const Volume& field() const { return ct ? *ct : indicator; }
};

std::vector<int> segmentLabels(const Study& study, const std::string& name) {
    render::ViewSettings one;
    render::Layer layer;
    layer.source = render::LayerSource::Segment;
    layer.name = name;
    one.layers = {layer};
    resolveSegmentLayers(one, study);
    return one.layers[0].segments;
}

// The voxels inside `inside` with a face neighbour outside it, in the index box [lo, hi] and off
// the volume's outermost layer.
template <class Inside>
std::vector<Index> boundaryVoxels(const Grid& g, Index lo, Index hi, const Inside& inside) {
    std::vector<Index> out;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], 1);
        hi[a] = std::min(hi[a], g.dims[a] - 2);
    }
    const std::ptrdiff_t step[3] = {1, g.dims[0], std::ptrdiff_t(g.dims[0]) * g.dims[1]};
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const std::size_t n = g.linearIndex(i, j, k);
                if (!inside(n))
                    continue;
                bool edge = false;
                for (int a = 0; a < 3 && !edge; ++a)
                    edge = !inside(std::size_t(std::ptrdiff_t(n) - step[a])) ||
                           !inside(std::size_t(std::ptrdiff_t(n) + step[a]));
                if (edge)
                    out.push_back({i, j, k});
            }
    return out;
}

// The points where the surface's field crosses its level on the edges between voxel centres in
// the index box [lo, hi] of the field's grid (exactly on the trilinear surface the renderer
// marches to), leaving out those on the scan's cut faces. An iso-surface counts only where the
// voxel below the level is air around the body.
void crossings(const Surface& s, Index lo, Index hi, const InsideScan& insideScan,
               std::vector<Vec3>& out) {
    const Grid& g = s.field().grid;
    const std::vector<int16_t>& v = s.field().voxels;
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], 0);
        hi[a] = std::min(hi[a], g.dims[a] - 1);
    }
    const std::size_t step[3] = {1, std::size_t(g.dims[0]),
                                 std::size_t(g.dims[0]) * std::size_t(g.dims[1])};
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const Index at{i, j, k};
                const std::size_t n = g.linearIndex(i, j, k);
                const double v0 = v[n];
                for (int a = 0; a < 3; ++a) {
                    if (at[std::size_t(a)] + 1 > hi[std::size_t(a)])
                        continue;
                    const std::size_t m = n + step[a];
                    const double v1 = v[m];
                    if ((v0 >= s.level) == (v1 >= s.level))
                        continue;
                    if (s.exterior && !(*s.exterior)[v0 < s.level ? n : m])
                        continue;
                    Vec3 p{double(i), double(j), double(k)};
                    p[a] += (s.level - v0) / (v1 - v0);
                    const Vec3 lps = g.indexToLps(p);
                    if (insideScan(lps))
                        out.push_back(lps);
                }
            }
}

Index box(const Grid& g, const Vec3& lps, int r, Index& hi) {
    const Vec3 p = g.lpsToIndex(lps);
    Index lo;
    for (int a = 0; a < 3; ++a) {
        const int c = int(std::lround(p[a]));
        lo[std::size_t(a)] = c - r;
        hi[std::size_t(a)] = c + r;
    }
    return lo;
}

Surface segmentSurface(const Study& study, const std::string& name, std::vector<int> labels) {
    Surface s;
    s.name = name;
    s.labels = std::move(labels);
    s.indicator = seg::smoothedIndicator(*study.labels, s.labels);
    const std::vector<bool> wanted = seg::labelSet(s.labels);
    const seg::IndexBox b = seg::segmentBounds(*study.labels, wanted, s.labels);
    const LabelMap& map = *study.labels;
    s.voxels =
        boundaryVoxels(map.grid, b.lo, b.hi, [&](std::size_t n) { return map.carries(n, wanted); });
    return s;
}

void requireSurface(const Surface& s) {
    if (s.voxels.empty())
        throw InputError(
            "closest approach: " + s.name +
            " has no surface inside the scan (only on the cut faces where the scan ends)");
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
                                const std::vector<std::string>& names, ExteriorCache* cache) {
    if (names.empty() || names.size() > 2)
        throw UsageError("closest approach: give one segment (to the context surface) or two");
    if (!study.labels)
        throw InputError("closest approach: segments need a label map (--labels FILE)");
    const Grid& vg = study.volume.grid;
    const InsideScan insideScan{vg};

    Surface a = segmentSurface(study, names[0], segmentLabels(study, names[0]));
    Surface b;
    if (names.size() == 2) {
        std::vector<int> labels = segmentLabels(study, names[1]);
        if (labels == a.labels)
            throw UsageError("closest approach: " + names[0] + " and " + names[1] +
                             " are the same segment");
        b = segmentSurface(study, names[1], std::move(labels));
    } else {
        const render::Layer* context = nullptr;
        for (const render::Layer& l : settings.layers)
            if (l.visible && l.role == render::LayerRole::Context &&
                (l.source == render::LayerSource::Iso ||
                 l.source == render::LayerSource::Segment)) {
                context = &l;
                break;
            }
        if (!context)
            throw UsageError(
                "closest approach to the context needs an iso-surface or segment context layer "
                "(e.g. --context iso:-500), or give two segments (e.g. kidney_right,liver)");
        if (context->source == render::LayerSource::Segment) {
            std::vector<int> labels =
                context->segments.empty() ? segmentLabels(study, context->name) : context->segments;
            if (labels == a.labels)
                throw UsageError("closest approach: " + names[0] +
                                 " is itself the context; give a second segment");
            b = segmentSurface(study, context->spec(), std::move(labels));
        } else {
            b.name = context->spec();
            b.ct = &study.volume;
            b.level = context->isoHu;
            ExteriorCache local;
            ExteriorCache& masks = cache ? *cache : local;
            auto& mask = masks[context->isoHu];
            if (!mask)
                mask = std::make_shared<const std::vector<bool>>(
                    exteriorBelow(study.volume, context->isoHu));
            b.exterior = mask;
            const std::vector<bool>& air = *mask;
            b.voxels = boundaryVoxels(vg, {0, 0, 0}, {vg.dims[0], vg.dims[1], vg.dims[2]},
                                      [&air](std::size_t n) { return !air[n]; });
        }
    }
    requireSurface(a);
    requireSurface(b);

    // Coarse: the signed distance to the first segment at every surface voxel of the other, on a
    // field that reaches far enough (a bound from samples of both surfaces).
    const double maxSpacing = std::max({vg.spacing.x, vg.spacing.y, vg.spacing.z});
    double bound2 = std::numeric_limits<double>::infinity();
    const std::size_t strideA = std::max<std::size_t>(1, a.voxels.size() / 2048),
                      strideB = std::max<std::size_t>(1, b.voxels.size() / 2048);
    for (std::size_t i = 0; i < a.voxels.size(); i += strideA) {
        const Vec3 pa =
            vg.indexToLps({double(a.voxels[i][0]), double(a.voxels[i][1]), double(a.voxels[i][2])});
        for (std::size_t j = 0; j < b.voxels.size(); j += strideB) {
            const Vec3 d = pa - vg.indexToLps({double(b.voxels[j][0]), double(b.voxels[j][1]),
                                               double(b.voxels[j][2])});
            bound2 = std::min(bound2, dot(d, d));
        }
    }
    const seg::SignedDistanceField field =
        seg::signedDistance(*study.labels, a.labels, std::sqrt(bound2) + 2 * maxSpacing);
    std::vector<std::pair<double, Index>> scored;
    for (const Index& q : b.voxels)
        if (const auto d = field.at(vg.indexToLps({double(q[0]), double(q[1]), double(q[2])})))
            scored.emplace_back(*d, q);
    if (scored.empty())
        throw InputError("closest approach: no point of " + b.name + " near " + a.name);
    const double coarse = std::min_element(scored.begin(), scored.end())->first;
    std::erase_if(scored, [&](const auto& s) { return s.first > coarse + 2 * maxSpacing; });
    std::sort(scored.begin(), scored.end(),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    if (scored.size() > kMaxCandidates)
        scored.resize(kMaxCandidates);

    // Refined on the surfaces themselves: around each candidate, the closest pair of points where
    // the two fields cross their levels; the first segment's part is looked for around the foot of
    // the candidate on its distance field.
    ClosestApproach best;
    best.distanceMm = std::numeric_limits<double>::infinity();
    std::vector<Vec3> pointsA, pointsB;
    for (const auto& [d, q] : scored) {
        const Vec3 p = vg.indexToLps({double(q[0]), double(q[1]), double(q[2])});
        Index hi;
        pointsB.clear();
        Index lo = box(b.field().grid, p, 2, hi);
        crossings(b, lo, hi, insideScan, pointsB);
        if (pointsB.empty())
            continue;
        Vec3 foot = p;
        Vec3 gradient;
        bool haveGradient = true;
        for (int axis = 0; axis < 3 && haveGradient; ++axis) {
            Vec3 h;
            h[axis] = maxSpacing;
            const auto plus = field.at(p + h), minus = field.at(p - h);
            haveGradient = plus && minus;
            if (haveGradient)
                gradient[axis] = (*plus - *minus) / (2 * maxSpacing);
        }
        if (haveGradient && length(gradient) > 0.1)
            foot = p - normalize(gradient) * d;
        for (int r : {3, 6}) {
            pointsA.clear();
            lo = box(a.field().grid, foot, r, hi);
            crossings(a, lo, hi, insideScan, pointsA);
            if (!pointsA.empty())
                break;
        }
        for (const Vec3& pa : pointsA)
            for (const Vec3& pb : pointsB) {
                const double mm = length(pa - pb);
                if (mm < best.distanceMm) {
                    best.distanceMm = mm;
                    best.lpsA = pa;
                    best.lpsB = pb;
                }
            }
    }
    if (!std::isfinite(best.distanceMm))
        throw InputError("closest approach: the surfaces of " + a.name + " and " + b.name +
                         " could not be found near each other inside the scan");
    // A surface voxel of the other inside the first segment: they overlap.
    if (coarse < 0)
        best.distanceMm = 0;
    best.nameA = a.name;
    best.nameB = b.name;
    best.hotspotLps = names.size() == 1 ? best.lpsB : (best.lpsA + best.lpsB) * 0.5;
    return best;
}

}  // namespace cv::app
