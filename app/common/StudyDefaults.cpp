#include "app/common/StudyDefaults.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace clearview::app {

double defaultRadiusMm(const Volume& volume) {
    return std::clamp(std::round(0.15 * volume.grid.diagonalMm()), 20.0, 60.0);
}

namespace {

// Voxels of at least `hu`. Counted a block at a time into a 32-bit sum, which the compiler turns
// into vector compares; std::count_if's 64-bit count stays scalar (43 ms against 13 ms over the
// 157 M voxels of a 512x512x600 CT, on the way to its first image).
std::size_t countAtLeast(const std::vector<int16_t>& v, int16_t hu) {
    constexpr std::size_t kBlock = 4096;
    std::size_t n = 0;
    for (std::size_t at = 0; at < v.size(); at += kBlock) {
        const std::size_t end = std::min(v.size(), at + kBlock);
        std::uint32_t inBlock = 0;
        for (std::size_t i = at; i < end; ++i)
            inBlock += v[i] >= hu ? 1u : 0u;
        n += inBlock;
    }
    return n;
}

}  // namespace

double defaultSkinIso(const Volume& volume) {
    return volume.values.hounsfield ? -500 : std::round(volume.values.skinValue);
}

double defaultBoneIso(const Volume& volume) {
    const std::vector<int16_t>& v = volume.voxels;
    const ValueScale& scale = volume.values;
    if (v.empty())
        return scale.fromHu(200);
    const double boneFrom = std::ceil(scale.fromHu(300));
    const std::size_t bone =
        boneFrom > kVoxelMax ? 0 : countAtLeast(v, int16_t(std::max(boneFrom, double(kVoxelMin))));
    if (bone * 2000 >= v.size())
        return std::round(scale.fromHu(200));
    // The 99.5th percentile by a histogram of the int16 range (no copy of the voxels).
    std::vector<std::size_t> histogram(65536, 0);
    for (const int16_t x : v)
        ++histogram[std::size_t(int(x) + 32768)];
    const std::size_t target = v.size() - v.size() / 200;
    std::size_t seen = 0;
    for (std::size_t i = 0; i < histogram.size(); ++i) {
        seen += histogram[i];
        if (seen >= target)
            return double(int(i) - 32768);
    }
    return std::round(scale.fromHu(200));
}

void fitDefaultLayersToStudy(render::ViewSettings& view, const Volume& volume,
                             const std::vector<bool>& isDefault) {
    std::optional<double> bone;  // the histogram once, and only when there is such a layer
    for (std::size_t i = 0; i < view.layers.size(); ++i) {
        render::Layer& l = view.layers[i];
        if (l.source != render::LayerSource::Iso || (i < isDefault.size() && !isDefault[i]))
            continue;
        if (l.role == render::LayerRole::Focus) {
            if (!bone)
                bone = defaultBoneIso(volume);
            l.isoHu = *bone;
        } else {
            l.isoHu = defaultSkinIso(volume);
        }
    }
}

double measuredDistanceScaleMm(render::Renderer& renderer, double fallbackMm) {
    const render::ViewSettings& s = renderer.settings();
    const bool alongNormal = s.importance != render::ImportanceMode::ViewDistance;
    std::vector<double> depths;
    const int w = renderer.width(), h = renderer.height();
    constexpr int kColumns = 24, kRows = 18;
    renderer.prepareProbes();
    for (int r = 0; r < kRows; ++r)
        for (int c = 0; c < kColumns; ++c) {
            const int x = (2 * c + 1) * w / (2 * kColumns), y = (2 * r + 1) * h / (2 * kRows);
            const render::PixelProbe p = renderer.probe(x, y);
            // The depth distance importance reads: along -N, else along the view (6.4).
            const std::optional<double>& d =
                alongNormal && p.normalDistanceMm ? p.normalDistanceMm : p.viewDistanceMm;
            if (d && *d > 0)
                depths.push_back(*d);
        }
    if (depths.empty())
        return fallbackMm;
    const auto at = depths.begin() + long(depths.size() * 9 / 10);
    std::nth_element(depths.begin(), at, depths.end());
    // Up to twice the proximity reach: a depth read along the view may lie beyond it.
    return std::clamp(std::round(2.0 * *at), 5.0, std::max(5.0, std::round(2 * s.maxProximityMm)));
}

}  // namespace clearview::app
