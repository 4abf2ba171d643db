#include "app/common/Proximity.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>

#include "segmentation/LabelOps.h"

namespace cv::app {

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

std::optional<HotspotProximity> closestFocusInHotspot(
    const Study& study, const render::ViewSettings& s,
    const std::vector<std::pair<std::string, const seg::SignedDistanceField*>>& focusFields,
    ExteriorCache* cache) {
    if (!s.hasFocusPoint || focusFields.empty() || !(s.radiusMm > 0))
        return std::nullopt;
    const Grid& g = study.volume.grid;
    // The index box around the sphere.
    std::array<int, 3> lo{g.dims[0], g.dims[1], g.dims[2]}, hi{-1, -1, -1};
    for (int n = 0; n < 8; ++n) {
        const Vec3 corner = s.focusPoint + Vec3{(n & 1) ? s.radiusMm : -s.radiusMm,
                                                (n & 2) ? s.radiusMm : -s.radiusMm,
                                                (n & 4) ? s.radiusMm : -s.radiusMm};
        const Vec3 p = g.lpsToIndex(corner);
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], int(std::floor(p[a])));
            hi[a] = std::max(hi[a], int(std::ceil(p[a])));
        }
    }
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], 0);
        hi[a] = std::min(hi[a], g.dims[a] - 1);
        if (lo[a] > hi[a])
            return std::nullopt;
    }
    // Context surfaces: each as an "inside" test on voxels. An iso-surface counts where it faces
    // the air outside the body (what the context shows: the skin, not the lungs' walls behind it).
    std::vector<std::function<bool(std::size_t)>> inside;
    ExteriorCache local;
    ExteriorCache& masks = cache ? *cache : local;
    for (const render::Layer& l : s.layers) {
        if (l.role != render::LayerRole::Context)
            continue;
        if (l.source == render::LayerSource::Iso) {
            auto& mask = masks[l.isoHu];
            if (!mask)
                mask =
                    std::make_shared<const std::vector<bool>>(exteriorBelow(study.volume, l.isoHu));
            std::shared_ptr<const std::vector<bool>> outside = mask;
            inside.emplace_back([outside](std::size_t n) { return !(*outside)[n]; });
        } else if (l.source == render::LayerSource::Segment && study.labels) {
            std::vector<bool> wanted = seg::labelSet(l.segments);
            inside.emplace_back(
                [&study, wanted](std::size_t n) { return study.labels->carries(n, wanted); });
        }
    }
    if (inside.empty())
        return std::nullopt;
    std::optional<HotspotProximity> best;
    const double r2 = s.radiusMm * s.radiusMm;
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const Vec3 p = g.indexToLps({double(i), double(j), double(k)});
                const Vec3 d = p - s.focusPoint;
                if (dot(d, d) > r2)
                    continue;
                const std::size_t n = g.linearIndex(i, j, k);
                bool surface = false;
                for (const auto& in : inside) {
                    if (!in(n))
                        continue;
                    // On the boundary: a face neighbour lies outside.
                    const int nb[6][3] = {{-1, 0, 0}, {1, 0, 0},  {0, -1, 0},
                                          {0, 1, 0},  {0, 0, -1}, {0, 0, 1}};
                    for (const auto& o : nb) {
                        const int a = i + o[0], b = j + o[1], c = k + o[2];
                        if (a < 0 || b < 0 || c < 0 || a >= g.dims[0] || b >= g.dims[1] ||
                            c >= g.dims[2])
                            continue;
                        if (!in(g.linearIndex(a, b, c))) {
                            surface = true;
                            break;
                        }
                    }
                    if (surface)
                        break;
                }
                if (!surface)
                    continue;
                for (const auto& [name, field] : focusFields) {
                    const auto dist = field->at(p);
                    if (!dist || *dist < 0)
                        continue;  // a context voxel inside the focus is not a gap
                    if (!best || *dist < best->mm)
                        best = HotspotProximity{*dist, p, name};
                }
            }
    return best;
}

}  // namespace cv::app
