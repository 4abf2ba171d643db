#include "segmentation/SmoothedIndicator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/data/Error.h"
#include "io/data/FreshMemory.h"
#include "io/data/Volume.h"
#include "segmentation/LabelOps.h"
#include "segmentation/Parallel.h"

namespace cv::seg {

namespace {

// What each voxel of the map says: 1 where it carries any of the labels (in any layer), by value.
std::vector<uint8_t> labelLookup(const std::vector<int>& labels) {
    std::vector<uint8_t> lut(65536, 0);
    for (int l : labels)
        if (l > 0 && l < 65536)
            lut[std::size_t(l)] = 1;
    return lut;
}

}  // namespace

std::vector<uint8_t> cropIndicator(const LabelMap& map, const std::vector<int>& labels,
                                   const std::array<int, 3>& start,
                                   const std::array<int, 3>& dims) {
    std::vector<uint8_t> out =
        io::freshVector<uint8_t>(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
    cropIndicator(map, labels, start, dims, out);
    return out;
}

void cropIndicator(const LabelMap& map, const std::vector<int>& labels,
                   const std::array<int, 3>& start, const std::array<int, 3>& dims,
                   std::vector<uint8_t>& out) {
    const Grid& g = map.grid;
    const std::vector<uint8_t> lut = labelLookup(labels);
    // The crop's columns inside the map: elsewhere it stays 0.
    const int i0 = std::max(0, -start[0]), i1 = std::min(dims[0], g.dims[0] - start[0]);
    parallelFor(dims[2], out.size() * (1 + map.moreLayers.size()), [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k) {
            const int sk = start[2] + k;
            if (sk < 0 || sk >= g.dims[2])
                continue;
            for (int j = 0; j < dims[1]; ++j) {
                const int sj = start[1] + j;
                if (sj < 0 || sj >= g.dims[1] || i0 >= i1)
                    continue;
                uint8_t* row = out.data() + (std::size_t(k) * dims[1] + j) * dims[0];
                const std::size_t from = g.linearIndex(start[0] + i0, sj, sk);
                const uint16_t* src = map.labels.data() + from;
                for (int i = i0; i < i1; ++i)
                    row[i] = lut[src[i - i0]];
                for (const auto& layer : map.moreLayers) {
                    const uint16_t* more = layer.data() + from;
                    for (int i = i0; i < i1; ++i)
                        row[i] = uint8_t(row[i] | lut[more[i - i0]]);
                }
            }
        }
    });
}

namespace {

// A 1D Gaussian along axis `axis` of a float field with dims d, from `in` into `out` (distinct).
// Past the ends the field is taken as its edge value. Each output voxel is the same sum in the
// same order (taps from -r to r) whichever axis and however the work is split.
void blurAxis(const std::vector<float>& in, std::vector<float>& out, const std::array<int, 3>& d,
              int axis, const std::vector<float>& kernel) {
    const int r = int(kernel.size() / 2);
    const int n = d[axis];
    const std::size_t nx = std::size_t(d[0]), plane = nx * std::size_t(d[1]);
    parallelFor(d[2], in.size() * kernel.size(), [&](int k0, int k1) {
        std::vector<float> acc(nx);
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < d[1]; ++j) {
                float* o = out.data() + std::size_t(k) * plane + std::size_t(j) * nx;
                if (axis == 0) {
                    const float* line = in.data() + std::size_t(k) * plane + std::size_t(j) * nx;
                    for (int i = 0; i < n; ++i) {
                        float sum = 0;
                        for (int t = -r; t <= r; ++t)
                            sum += kernel[std::size_t(t + r)] *
                                   line[std::size_t(std::clamp(i + t, 0, n - 1))];
                        o[i] = sum;
                    }
                    continue;
                }
                // Along j or k: whole rows at a time, each voxel's taps in the same order.
                const int at = axis == 1 ? j : k;
                std::fill(acc.begin(), acc.end(), 0.0f);
                for (int t = -r; t <= r; ++t) {
                    const int q = std::clamp(at + t, 0, n - 1);
                    const float* src =
                        in.data() + (axis == 1 ? std::size_t(k) * plane + std::size_t(q) * nx
                                               : std::size_t(q) * plane + std::size_t(j) * nx);
                    const float w = kernel[std::size_t(t + r)];
                    for (std::size_t i = 0; i < nx; ++i)
                        acc[i] += w * src[i];
                }
                std::copy(acc.begin(), acc.end(), o);
            }
    });
}

}  // namespace

Volume smoothedIndicator(const LabelMap& map, const std::vector<int>& labels, double sigma,
                         int margin) {
    return smoothedIndicator(map, labelExtents(map), labels, sigma, margin);
}

Volume smoothedIndicator(const LabelMap& map, const LabelExtents& extents,
                         const std::vector<int>& labels, double sigma, int margin) {
    Scratch scratch;
    return smoothedIndicator(map, extents, labels, scratch, sigma, margin);
}

Volume smoothedIndicator(const LabelMap& map, const LabelExtents& extents,
                         const std::vector<int>& labels, Scratch& scratch, double sigma,
                         int margin) {
    const Grid& g = map.grid;
    const IndexBox box = segmentBounds(map, extents, labels);
    const std::array<int, 3>& lo = box.lo;
    const std::array<int, 3>& hi = box.hi;
    // The crop may extend past the map: the indicator is 0 there, and the surface stays closed.
    std::array<int, 3> start, dims;
    for (int a = 0; a < 3; ++a) {
        start[a] = lo[a] - margin;
        dims[a] = hi[a] - lo[a] + 1 + 2 * margin;
    }
    const std::size_t count = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<uint8_t>& inside = scratch.zeros(0, count);
    cropIndicator(map, labels, start, dims, inside);
    // Two fields the blur passes between them (f holds the latest).
    std::vector<float>& f = scratch.floats(0, count);
    std::vector<float>& other = scratch.floats(1, count);
    parallelFor(dims[2], f.size(), [&](int k0, int k1) {
        const std::size_t plane = std::size_t(dims[0]) * dims[1];
        for (std::size_t n = std::size_t(k0) * plane; n < std::size_t(k1) * plane; ++n)
            f[n] = inside[n] ? 1.0f : 0.0f;
    });
    // Along an axis where the segment is only a few voxels thick (a structure on one or two slices
    // of a thin study) the full sigma would blur it below 0.5 and its surface would vanish: there
    // the blur narrows to a quarter of the thickness, which keeps the centre above 0.95.
    for (int axis = 0; axis < 3; ++axis) {
        const double s = std::min(sigma, (hi[axis] - lo[axis] + 1) / 4.0);
        if (!(s > 0))
            continue;
        const int r = std::max(1, int(std::ceil(3 * s)));
        std::vector<float> kernel(std::size_t(2 * r + 1));
        float sum = 0;
        for (int k = -r; k <= r; ++k)
            sum += kernel[std::size_t(k + r)] = float(std::exp(-0.5 * k * k / (s * s)));
        for (float& w : kernel)
            w /= sum;
        blurAxis(f, other, dims, axis, kernel);
        f.swap(other);
    }
    Volume out;
    out.grid.dims = dims;
    out.grid.spacing = g.spacing;
    out.grid.direction = g.direction;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    out.voxels = io::freshVector<int16_t>(f.size());
    parallelFor(dims[2], f.size(), [&](int k0, int k1) {
        const std::size_t plane = std::size_t(dims[0]) * dims[1];
        for (std::size_t n = std::size_t(k0) * plane; n < std::size_t(k1) * plane; ++n)
            out.voxels[n] =
                int16_t(std::lround(std::clamp(f[n], 0.0f, 1.0f) * float(kIndicatorOne)));
    });
    return out;
}

}  // namespace cv::seg
