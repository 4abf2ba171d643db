#include "app/common/Proximity.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <limits>

#include "app/common/LayerData.h"
#include "core/Error.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::app {

std::vector<bool> exteriorBelow(const Volume& volume, double iso) {
    const Grid& g = volume.grid;
    std::vector<bool> outside(g.voxelCount(), false);
    // Breadth first: the queue holds one wave front (about a cross-section of the volume); a
    // depth-first stack holds a large share of the air voxels (measured on 512^3 voxels of air
    // around a ball: 340 MB of stack against 13 MB of queue).
    std::deque<std::size_t> queue;
    auto seed = [&](int i, int j, int k) {
        const std::size_t n = g.linearIndex(i, j, k);
        if (!outside[n] && volume.voxels[n] < iso) {
            outside[n] = true;
            queue.push_back(n);
        }
    };
    // Seeds: the air on each of the volume's six faces that reaches the face's rim within the face,
    // the air around the body. Air the body encloses where the scan cuts through it (the lungs,
    // bowel gas or the trachea on the end slices) is inside the patient: seeded from there, the
    // flood would make the lungs' walls skin.
    for (int axis = 0; axis < 3; ++axis) {
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3, nu = g.dims[a1], nv = g.dims[a2];
        for (const int side : {0, g.dims[axis] - 1}) {
            std::vector<bool> seen(std::size_t(nu) * std::size_t(nv), false);
            std::deque<std::array<int, 2>> face;
            auto visit = [&](int u, int v) {
                if (u < 0 || v < 0 || u >= nu || v >= nv || seen[std::size_t(v) * nu + u])
                    return;
                std::array<int, 3> idx{};
                idx[axis] = side;
                idx[a1] = u;
                idx[a2] = v;
                if (!(volume.voxels[g.linearIndex(idx[0], idx[1], idx[2])] < iso))
                    return;
                seen[std::size_t(v) * nu + u] = true;
                face.push_back({u, v});
                seed(idx[0], idx[1], idx[2]);
            };
            for (int u = 0; u < nu; ++u)
                visit(u, 0), visit(u, nv - 1);
            for (int v = 0; v < nv; ++v)
                visit(0, v), visit(nu - 1, v);
            while (!face.empty()) {
                const auto [u, v] = face.front();
                face.pop_front();
                visit(u - 1, v), visit(u + 1, v), visit(u, v - 1), visit(u, v + 1);
            }
        }
    }
    const std::size_t sx = 1, sy = std::size_t(g.dims[0]), sz = sy * std::size_t(g.dims[1]);
    while (!queue.empty()) {
        const std::size_t n = queue.front();
        queue.pop_front();
        const int i = int(n % sy), j = int((n / sy) % std::size_t(g.dims[1])), k = int(n / sz);
        auto visit = [&](std::size_t m) {
            if (!outside[m] && volume.voxels[m] < iso) {
                outside[m] = true;
                queue.push_back(m);
            }
        };
        if (i > 0)
            visit(n - sx);
        if (i + 1 < g.dims[0])
            visit(n + sx);
        if (j > 0)
            visit(n - sy);
        if (j + 1 < g.dims[1])
            visit(n + sy);
        if (k > 0)
            visit(n - sz);
        if (k + 1 < g.dims[2])
            visit(n + sz);
    }
    return outside;
}

const render::Layer* contextSurfaceLayer(const render::ViewSettings& settings) {
    for (const render::Layer& l : settings.layers)
        if (l.visible && l.role == render::LayerRole::Context &&
            (l.source == render::LayerSource::Iso || l.source == render::LayerSource::Segment))
            return &l;
    return nullptr;
}

MeasuredSurface segmentSurface(const Study& study, const std::string& name,
                               const std::vector<int>& labels, ProximityCache& cache) {
    if (!study.labels)
        throw InputError("segment \"" + name + "\" needs a label map (--labels FILE)");
    MeasuredSurface s;
    s.name = name;
    s.level = 0.5 * kIndicatorOne;
    std::shared_ptr<const Volume>& field = cache.indicators[labels];
    if (!field)
        field = std::make_shared<const Volume>(seg::smoothedIndicator(*study.labels, labels));
    s.field = field;
    return s;
}

MeasuredSurface layerSurface(const Study& study, const render::Layer& layer,
                             ProximityCache& cache) {
    if (layer.source == render::LayerSource::Segment) {
        std::vector<int> labels = layer.segments;
        if (labels.empty()) {
            render::ViewSettings one;
            one.layers = {layer};
            resolveSegmentLayers(one, study);
            labels = one.layers[0].segments;
        }
        return segmentSurface(study, layer.spec(), labels, cache);
    }
    MeasuredSurface s;
    s.name = layer.spec();
    // The study outlives every figure made from it: the CT is lent, not shared.
    s.field = std::shared_ptr<const Volume>(std::shared_ptr<const Volume>(), &study.volume);
    s.level = layer.isoHu;
    std::shared_ptr<const std::vector<bool>>& mask = cache.exteriors[layer.isoHu];
    if (!mask)
        mask = std::make_shared<const std::vector<bool>>(exteriorBelow(study.volume, layer.isoHu));
    s.exterior = mask;
    return s;
}

std::vector<Vec3> surfacePoints(const MeasuredSurface& s, const Grid& scan,
                                const std::optional<std::pair<Vec3, Vec3>>& box) {
    const Grid& g = s.field->grid;
    const std::vector<int16_t>& v = s.field->voxels;
    std::array<int, 3> lo{0, 0, 0}, hi{g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1};
    if (box) {
        std::array<int, 3> blo{g.dims[0], g.dims[1], g.dims[2]}, bhi{-1, -1, -1};
        for (int n = 0; n < 8; ++n) {
            const Vec3 corner{(n & 1) ? box->second.x : box->first.x,
                              (n & 2) ? box->second.y : box->first.y,
                              (n & 4) ? box->second.z : box->first.z};
            const Vec3 p = g.lpsToIndex(corner);
            for (int a = 0; a < 3; ++a) {
                blo[std::size_t(a)] = std::min(blo[std::size_t(a)], int(std::floor(p[a])));
                bhi[std::size_t(a)] = std::max(bhi[std::size_t(a)], int(std::ceil(p[a])));
            }
        }
        for (int a = 0; a < 3; ++a) {
            lo[std::size_t(a)] = std::max(lo[std::size_t(a)], blo[std::size_t(a)]);
            hi[std::size_t(a)] = std::min(hi[std::size_t(a)], bhi[std::size_t(a)]);
        }
    }
    std::vector<Vec3> out;
    for (int a = 0; a < 3; ++a)
        if (lo[std::size_t(a)] > hi[std::size_t(a)])
            return out;
    // Off the scan's outermost voxel layer, to a rounding of the grids' decimals.
    const Mat3 toScan = inverse(scan.indexToLpsMatrix());
    auto insideScan = [&](const Vec3& lps) {
        const Vec3 p = toScan * (lps - scan.origin);
        for (int a = 0; a < 3; ++a)
            if (!(p[a] >= 1 - 1e-6 && p[a] <= scan.dims[a] - 2 + 1e-6))
                return false;
        return true;
    };
    const std::size_t step[3] = {1, std::size_t(g.dims[0]),
                                 std::size_t(g.dims[0]) * std::size_t(g.dims[1])};
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const int at[3] = {i, j, k};
                const std::size_t n = g.linearIndex(i, j, k);
                const double v0 = v[n];
                for (int a = 0; a < 3; ++a) {
                    if (at[a] + 1 > hi[std::size_t(a)])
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
    return out;
}

std::optional<double> distanceToSegment(const seg::SignedDistanceField& segment, const Vec3& lps) {
    const std::optional<double> d = segment.at(lps);
    if (!d)
        return std::nullopt;
    return std::max(0.0, *d);
}

std::optional<SurfaceGap> surfaceGap(const seg::SignedDistanceField& segment,
                                     const std::vector<Vec3>& points) {
    std::optional<SurfaceGap> best;
    Vec3 touchSum;
    std::size_t touching = 0;
    for (const Vec3& p : points) {
        const std::optional<double> d = segment.at(p);
        if (!d)
            continue;
        if (*d <= 0) {
            touchSum = touchSum + p;
            ++touching;
        }
        if (!best || *d < best->mm)
            best = SurfaceGap{*d, p, p};
    }
    if (!best)
        return best;
    if (touching > 0) {
        // They touch or overlap: the point where, of those of the other surface that lie on or
        // in the segment, nearest the middle of them all.
        const Vec3 middle = touchSum / double(touching);
        double nearest = std::numeric_limits<double>::infinity();
        for (const Vec3& p : points)
            if (const std::optional<double> d = segment.at(p);
                d && *d <= 0 && length(p - middle) < nearest) {
                nearest = length(p - middle);
                best = SurfaceGap{0, p, p};
            }
        return best;
    }
    // The foot: down the field's gradient (central differences a voxel wide), the distance away.
    const Grid& g = segment.grid;
    const double h = std::min({g.spacing.x, g.spacing.y, g.spacing.z});
    Vec3 gradient;
    for (int a = 0; a < 3; ++a) {
        Vec3 e;
        e[a] = h;
        const auto plus = segment.at(best->onOther + e), minus = segment.at(best->onOther - e);
        if (!plus || !minus)
            return best;  // at the field's edge: no direction to give
        gradient[a] = (*plus - *minus) / (2 * h);
    }
    if (length(gradient) > 0.1)
        best->onSegment = best->onOther - normalize(gradient) * best->mm;
    return best;
}

std::optional<HotspotProximity> closestFocusInHotspot(
    const Study& study, const render::ViewSettings& s,
    const std::vector<std::pair<std::string, const seg::SignedDistanceField*>>& focusFields,
    ProximityCache* cache) {
    if (!s.hasFocusPoint || focusFields.empty() || !(s.radiusMm > 0))
        return std::nullopt;
    const render::Layer* context = contextSurfaceLayer(s);
    if (!context || (context->source == render::LayerSource::Segment && !study.labels))
        return std::nullopt;
    ProximityCache local;
    const MeasuredSurface surface = layerSurface(study, *context, cache ? *cache : local);
    const Vec3 r{s.radiusMm, s.radiusMm, s.radiusMm};
    std::vector<Vec3> points =
        surfacePoints(surface, study.volume.grid, std::pair{s.focusPoint - r, s.focusPoint + r});
    std::erase_if(points, [&](const Vec3& p) { return length(p - s.focusPoint) > s.radiusMm; });
    std::optional<HotspotProximity> best;
    for (const auto& [name, field] : focusFields)
        if (const auto gap = surfaceGap(*field, points); gap && (!best || gap->mm < best->mm))
            best = HotspotProximity{gap->mm, gap->onOther, name};
    return best;
}

double distanceStepMm(const Grid& grid) {
    const double half = 0.5 * std::max({grid.spacing.x, grid.spacing.y, grid.spacing.z});
    double step = 0.1;
    for (const double s : {0.2, 0.5, 1.0, 2.0, 5.0})
        if (s <= half + 1e-9)
            step = s;
    return step;
}

double roundedDistanceMm(double mm, double stepMm) {
    const double r = std::round(mm / stepMm) * stepMm;
    return r == 0 ? 0.0 : r;  // never "-0"
}

std::string distanceText(double mm, double stepMm) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*f mm", stepMm < 1 ? 1 : 0, roundedDistanceMm(mm, stepMm));
    return text;
}

}  // namespace clearview::app
