#include "segmentation/LabelOps.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"

namespace clearview::seg {

std::vector<SegmentStats> segmentStats(const LabelMap& map) {
    std::unordered_map<int, std::size_t> slot;
    std::vector<SegmentStats> out(map.segments.size());
    std::vector<Vec3> indexSum(map.segments.size());
    for (std::size_t i = 0; i < map.segments.size(); ++i) {
        slot[map.segments[i].value] = i;
        out[i].value = map.segments[i].value;
    }
    const Grid& g = map.grid;
    auto count = [&](const std::vector<uint16_t>& layer) {
        std::size_t n = 0;
        for (int k = 0; k < g.dims[2]; ++k)
            for (int j = 0; j < g.dims[1]; ++j)
                for (int i = 0; i < g.dims[0]; ++i, ++n) {
                    const int l = layer[n];
                    if (l == 0)
                        continue;
                    const auto it = slot.find(l);
                    if (it == slot.end())
                        continue;
                    ++out[it->second].voxels;
                    indexSum[it->second] =
                        indexSum[it->second] + Vec3{double(i), double(j), double(k)};
                }
    };
    count(map.labels);
    for (const auto& layer : map.moreLayers)
        count(layer);
    for (std::size_t s = 0; s < out.size(); ++s)
        if (out[s].voxels > 0)
            out[s].centroidLps = g.indexToLps(indexSum[s] / double(out[s].voxels));
    return out;
}

namespace {

// Calls f(targetLinearIndex, sourceLinearIndex or -1) for every voxel of target.
template <typename F>
void forEachMapped(const Grid& source, const Grid& target, F f) {
    // source index = A * target index + b, an affine map: step it incrementally along i.
    const Mat3 A = inverse(source.indexToLpsMatrix()) * target.indexToLpsMatrix();
    const Vec3 b = source.lpsToIndex(target.origin);
    const Vec3 di = A.column(0);
    std::size_t n = 0;
    for (int k = 0; k < target.dims[2]; ++k)
        for (int j = 0; j < target.dims[1]; ++j) {
            Vec3 p = A * Vec3{0, double(j), double(k)} + b;
            for (int i = 0; i < target.dims[0]; ++i, ++n, p = p + di) {
                const long si = std::lround(p.x), sj = std::lround(p.y), sk = std::lround(p.z);
                const bool inside = si >= 0 && sj >= 0 && sk >= 0 && si < source.dims[0] &&
                                    sj < source.dims[1] && sk < source.dims[2];
                f(n, inside ? long(source.linearIndex(int(si), int(sj), int(sk))) : -1L);
            }
        }
}

// The segment the labels make is empty: no box to give.
[[noreturn]] void throwNoVoxelCarries(const LabelMap& map, const std::vector<int>& labels) {
    std::string list;
    for (int l : labels)
        list += (list.empty() ? "" : ", ") + std::to_string(l);
    throw InputError(map.sourcePath + ": no voxel carries label " + list);
}

}  // namespace

LabelMap resampleNearest(const LabelMap& map, const Grid& target) {
    LabelMap out;
    out.grid = target;
    out.segments = map.segments;
    out.sourcePath = map.sourcePath;
    out.warnings = map.warnings;
    out.labels = freshVector<uint16_t>(target.voxelCount());
    out.moreLayers.resize(map.moreLayers.size());
    for (std::vector<uint16_t>& layer : out.moreLayers)
        layer = freshVector<uint16_t>(target.voxelCount());
    forEachMapped(map.grid, target, [&](std::size_t t, long s) {
        if (s < 0)
            return;
        out.labels[t] = map.labels[std::size_t(s)];
        for (std::size_t l = 0; l < map.moreLayers.size(); ++l)
            out.moreLayers[l][t] = map.moreLayers[l][std::size_t(s)];
    });
    return out;
}

std::vector<bool> labelSet(const std::vector<int>& labels) {
    std::vector<bool> wanted(65536, false);
    for (int l : labels)
        if (l > 0 && l < 65536)
            wanted[std::size_t(l)] = true;
    return wanted;
}

IndexBox segmentBounds(const LabelMap& map, const std::vector<bool>& wanted,
                       const std::vector<int>& labels) {
    const Grid& g = map.grid;
    IndexBox box{{g.dims[0], g.dims[1], g.dims[2]}, {-1, -1, -1}};
    std::size_t n = 0;
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i, ++n)
                if (map.carries(n, wanted)) {
                    box.lo = {std::min(box.lo[0], i), std::min(box.lo[1], j),
                              std::min(box.lo[2], k)};
                    box.hi = {std::max(box.hi[0], i), std::max(box.hi[1], j),
                              std::max(box.hi[2], k)};
                }
    if (box.hi[0] < 0)
        throwNoVoxelCarries(map, labels);
    return box;
}

LabelExtents labelExtents(const LabelMap& map) {
    const Grid& g = map.grid;
    const std::size_t voxels = g.voxelCount() * (1 + map.moreLayers.size());
    const int threads = threadsFor(g.dims[2], voxels);
    std::vector<LabelExtents> part(std::size_t(threads), LabelExtents(65536));
    // Each thread its own slices and its own table; runs of one label along a row count once.
    parallelFor(threads, voxels, [&](int t0, int t1) {
        for (int t = t0; t < t1; ++t) {
            LabelExtents& e = part[std::size_t(t)];
            const int k0 = int(long(g.dims[2]) * t / threads);
            const int k1 = int(long(g.dims[2]) * (t + 1) / threads);
            auto scan = [&](const std::vector<uint16_t>& layer) {
                for (int k = k0; k < k1; ++k)
                    for (int j = 0; j < g.dims[1]; ++j) {
                        const uint16_t* row = layer.data() + g.linearIndex(0, j, k);
                        for (int i = 0; i < g.dims[0];) {
                            const uint16_t l = row[i];
                            int end = i + 1;
                            while (end < g.dims[0] && row[end] == l)
                                ++end;
                            if (l != 0) {
                                LabelExtent& x = e[l];
                                x.voxels += std::size_t(end - i);
                                x.box.lo = {std::min(x.box.lo[0], i), std::min(x.box.lo[1], j),
                                            std::min(x.box.lo[2], k)};
                                x.box.hi = {std::max(x.box.hi[0], end - 1),
                                            std::max(x.box.hi[1], j), std::max(x.box.hi[2], k)};
                            }
                            i = end;
                        }
                    }
            };
            scan(map.labels);
            for (const auto& layer : map.moreLayers)
                scan(layer);
        }
    });
    LabelExtents out = std::move(part[0]);
    for (std::size_t t = 1; t < part.size(); ++t)
        for (std::size_t l = 1; l < out.size(); ++l) {
            const LabelExtent& x = part[t][l];
            if (x.voxels == 0)
                continue;
            LabelExtent& y = out[l];
            y.voxels += x.voxels;
            for (int a = 0; a < 3; ++a) {
                y.box.lo[std::size_t(a)] =
                    std::min(y.box.lo[std::size_t(a)], x.box.lo[std::size_t(a)]);
                y.box.hi[std::size_t(a)] =
                    std::max(y.box.hi[std::size_t(a)], x.box.hi[std::size_t(a)]);
            }
        }
    return out;
}

IndexBox segmentBounds(const LabelMap& map, const LabelExtents& extents,
                       const std::vector<int>& labels) {
    const Grid& g = map.grid;
    IndexBox box{{g.dims[0], g.dims[1], g.dims[2]}, {-1, -1, -1}};
    for (int l : labels) {
        if (l <= 0 || l >= int(extents.size()) || extents[std::size_t(l)].voxels == 0)
            continue;
        const IndexBox& b = extents[std::size_t(l)].box;
        for (std::size_t a = 0; a < 3; ++a) {
            box.lo[a] = std::min(box.lo[a], b.lo[a]);
            box.hi[a] = std::max(box.hi[a], b.hi[a]);
        }
    }
    if (box.hi[0] < 0)
        throwNoVoxelCarries(map, labels);
    return box;
}

std::size_t overlapVoxels(const LabelMap& map, const Grid& target) {
    std::size_t count = 0;
    forEachMapped(map.grid, target, [&](std::size_t, long s) { count += s >= 0 ? 1 : 0; });
    return count;
}

}  // namespace clearview::seg
