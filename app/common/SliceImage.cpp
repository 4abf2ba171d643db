#include "app/common/SliceImage.h"

#include <algorithm>
#include <cmath>

#include "core/NoData.h"

namespace clearview::app {

std::vector<double> slabOffsetsMm(const SlicePlane& plane, const Grid& grid, const Slab& slab) {
    if (!slab.thick())
        return {0.0};
    const double step = sliceStepMm(grid, plane.normal);
    // A slice centre exactly at the slab's face counts as inside (a 6 mm slab on 3 mm slices
    // takes three), whatever the rounding of the step.
    const int n = int(std::floor(slab.thicknessMm / 2 / step + 1e-6));
    std::vector<double> offsets;
    for (int k = -n; k <= n; ++k)
        offsets.push_back(k * step);
    return offsets;
}

SliceSamples sampleSlice(const Volume& volume, const SlicePlane& p, const Slab& slab) {
    SliceSamples s;
    s.width = p.width;
    s.height = p.height;
    const std::size_t n = std::size_t(p.width) * std::size_t(p.height);
    s.values.assign(n, 0.0f);
    s.kind.assign(n, SliceSample::Outside);
    s.noDataX0 = p.width;
    s.noDataY0 = p.height;
    const Grid& grid = volume.grid;
    const Mat3 toIndex = inverse(grid.indexToLpsMatrix());
    const Vec3 di = toIndex * (p.right * p.mmPerPixel);
    const std::vector<double> offsets = slabOffsetsMm(p, grid, slab);
    std::vector<Vec3> along;  // each offset in voxel index units
    along.reserve(offsets.size());
    for (double o : offsets)
        along.push_back(toIndex * (p.normal * o));
    // Stretches without slices stay without: never interpolated (docs/RENDERING.md, "No data").
    const std::vector<NoDataSlab> noData = noDataSlabs(volume);
    for (int y = 0; y < p.height; ++y) {
        Vec3 idx = toIndex * (p.lpsAt(0, y) - grid.origin);
        for (int x = 0; x < p.width; ++x, idx = idx + di) {
            int count = 0;
            bool missing = false;
            double acc = 0;
            for (std::size_t k = 0; k < along.size() && !missing; ++k) {
                double v = 0;
                if (!sampleTrilinear(grid, volume.voxels, idx + along[k], v))
                    continue;
                if (!noData.empty() && inNoData(noData, p.lpsAt(x, y) + p.normal * offsets[k])) {
                    missing = true;
                    break;
                }
                if (count == 0)
                    acc = v;
                else if (slab.mode == SlabMode::Mip || !slab.thick())
                    acc = std::max(acc, v);
                else if (slab.mode == SlabMode::MinIp)
                    acc = std::min(acc, v);
                else
                    acc += v;
                ++count;
            }
            const std::size_t at = std::size_t(y) * std::size_t(p.width) + std::size_t(x);
            if (missing) {
                s.kind[at] = SliceSample::NoData;
                s.noDataX0 = std::min(s.noDataX0, x);
                s.noDataY0 = std::min(s.noDataY0, y);
                s.noDataX1 = std::max(s.noDataX1, x);
                s.noDataY1 = std::max(s.noDataY1, y);
            } else if (count > 0) {
                s.kind[at] = SliceSample::Data;
                s.values[at] =
                    float(slab.thick() && slab.mode == SlabMode::Mean ? acc / count : acc);
            }
        }
    }
    return s;
}

render::RgbaImage sliceGreyImage(const SliceSamples& s, double window, double level, int stripePx) {
    render::RgbaImage im;
    im.width = s.width;
    im.height = s.height;
    im.pixels.assign(std::size_t(s.width) * std::size_t(s.height) * 4, 255);
    const int stripe = std::max(stripePx, 1);
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t at = std::size_t(y) * std::size_t(s.width) + std::size_t(x);
            uint8_t* px = im.at(x, y);
            std::array<uint8_t, 3> c{0, 0, 0};
            if (s.kind[at] == SliceSample::Data) {
                const auto g = uint8_t(windowed(s.values[at], window, level));
                c = {g, g, g};
            } else if (s.kind[at] == SliceSample::NoData) {
                c = ((x + y) / stripe) % 2 ? std::array<uint8_t, 3>{58, 44, 44}
                                           : std::array<uint8_t, 3>{30, 24, 24};
            }
            px[0] = c[0];
            px[1] = c[1];
            px[2] = c[2];
        }
    return im;
}

std::vector<int> sliceLabelValues(const LabelMap& labels, const SlicePlane& p, int hidden) {
    std::vector<int> out(std::size_t(p.width) * std::size_t(p.height), 0);
    const Grid& grid = labels.grid;
    const Mat3 toIndex = inverse(grid.indexToLpsMatrix());
    const Vec3 di = toIndex * (p.right * p.mmPerPixel);
    for (int y = 0; y < p.height; ++y) {
        Vec3 idx = toIndex * (p.lpsAt(0, y) - grid.origin);
        for (int x = 0; x < p.width; ++x, idx = idx + di) {
            const long i = std::lround(idx.x), j = std::lround(idx.y), k = std::lround(idx.z);
            if (i < 0 || j < 0 || k < 0 || i >= grid.dims[0] || j >= grid.dims[1] ||
                k >= grid.dims[2])
                continue;
            const std::size_t n = grid.linearIndex(int(i), int(j), int(k));
            int value = labels.labels[n] == hidden ? 0 : labels.labels[n];
            for (std::size_t l = 0; value == 0 && l < labels.moreLayers.size(); ++l)
                value = labels.moreLayers[l][n] == hidden ? 0 : labels.moreLayers[l][n];
            out[std::size_t(y) * std::size_t(p.width) + std::size_t(x)] = value;
        }
    }
    return out;
}

void overlaySegments(render::RgbaImage& im, const std::vector<int>& labelAt,
                     const std::vector<Segment>& segments, double opacity, bool outline) {
    if (opacity <= 0 || segments.empty() ||
        labelAt.size() != std::size_t(im.width) * std::size_t(im.height))
        return;
    int most = 0;
    for (const Segment& s : segments)
        most = std::max(most, s.value);
    std::vector<const Segment*> segmentOf(std::size_t(most) + 1, nullptr);
    for (const Segment& s : segments)
        if (s.value > 0)
            segmentOf[std::size_t(s.value)] = &s;
    const int w = im.width, h = im.height;
    auto label = [&](int x, int y) { return labelAt[std::size_t(y) * std::size_t(w) + x]; };
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int value = label(x, y);
            if (value <= 0 || value > most || !segmentOf[std::size_t(value)])
                continue;
            if (outline) {
                auto other = [&](int xx, int yy) {
                    return xx >= 0 && yy >= 0 && xx < w && yy < h && label(xx, yy) != value;
                };
                if (!other(x - 1, y) && !other(x + 1, y) && !other(x, y - 1) && !other(x, y + 1))
                    continue;
            }
            const Segment& s = *segmentOf[std::size_t(value)];
            const double t = opacity * s.opacity;  // the overlay's opacity and the segment's own
            uint8_t* px = im.at(x, y);
            for (int c = 0; c < 3; ++c)
                px[c] = uint8_t((1 - t) * px[c] + t * s.color[std::size_t(c)]);
        }
}

}  // namespace clearview::app
