#include "segmentation/LabelOps.h"

#include <cmath>
#include <unordered_map>

namespace cv::seg {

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
                    if (l == 0) continue;
                    const auto it = slot.find(l);
                    if (it == slot.end()) continue;
                    ++out[it->second].voxels;
                    indexSum[it->second] = indexSum[it->second] + Vec3{double(i), double(j), double(k)};
                }
    };
    count(map.labels);
    for (const auto& layer : map.moreLayers) count(layer);
    for (std::size_t s = 0; s < out.size(); ++s)
        if (out[s].voxels > 0) out[s].centroidLps = g.indexToLps(indexSum[s] / double(out[s].voxels));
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

}  // namespace

LabelMap resampleNearest(const LabelMap& map, const Grid& target) {
    LabelMap out;
    out.grid = target;
    out.segments = map.segments;
    out.sourcePath = map.sourcePath;
    out.warnings = map.warnings;
    out.labels.assign(target.voxelCount(), 0);
    out.moreLayers.assign(map.moreLayers.size(), std::vector<uint16_t>(target.voxelCount(), 0));
    forEachMapped(map.grid, target, [&](std::size_t t, long s) {
        if (s < 0) return;
        out.labels[t] = map.labels[std::size_t(s)];
        for (std::size_t l = 0; l < map.moreLayers.size(); ++l) out.moreLayers[l][t] = map.moreLayers[l][std::size_t(s)];
    });
    return out;
}

std::size_t overlapVoxels(const LabelMap& map, const Grid& target) {
    std::size_t count = 0;
    forEachMapped(map.grid, target, [&](std::size_t, long s) { count += s >= 0 ? 1 : 0; });
    return count;
}

}  // namespace cv::seg
