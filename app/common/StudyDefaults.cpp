#include "app/common/StudyDefaults.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace cv::app {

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

double defaultBoneIsoHu(const Volume& volume) {
    const std::vector<int16_t>& v = volume.voxels;
    if (v.empty())
        return 300;
    const std::size_t bone = countAtLeast(v, 300);
    if (bone * 2000 >= v.size())
        return 300;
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
    return 300;
}

void fitIsoFocusToStudy(render::ViewSettings& view, const Volume& volume) {
    std::optional<double> iso;  // the histogram once, and only when there is such a layer
    for (render::Layer& l : view.layers)
        if (l.role == render::LayerRole::Focus && l.source == render::LayerSource::Iso) {
            if (!iso)
                iso = defaultBoneIsoHu(volume);
            l.isoHu = *iso;
        }
}

double measuredDistanceScaleMm(render::Renderer& renderer, double fallbackMm) {
    std::vector<double> depths;
    const int w = renderer.width(), h = renderer.height();
    constexpr int kColumns = 24, kRows = 18;
    for (int r = 0; r < kRows; ++r)
        for (int c = 0; c < kColumns; ++c) {
            const int x = (2 * c + 1) * w / (2 * kColumns), y = (2 * r + 1) * h / (2 * kRows);
            const render::PixelProbe p = renderer.probe(x, y);
            if (p.viewDistanceMm && *p.viewDistanceMm > 0)
                depths.push_back(*p.viewDistanceMm);
        }
    if (depths.empty())
        return fallbackMm;
    std::nth_element(depths.begin(), depths.begin() + long(depths.size() / 2), depths.end());
    return std::clamp(std::round(depths[depths.size() / 2]), 5.0, 50.0);
}

}  // namespace cv::app
