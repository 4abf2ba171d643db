#include "segmentation/SmoothedIndicator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "io/data/Error.h"
#include "io/data/Volume.h"
#include "segmentation/LabelOps.h"

namespace cv::seg {

namespace {

// In-place 1D Gaussian along axis `axis` of a float field with dims d.
void blurAxis(std::vector<float>& f, const std::array<int, 3>& d, int axis,
              const std::vector<float>& kernel) {
    const int r = int(kernel.size() / 2);
    const int n = d[axis];
    const std::size_t stride =
        axis == 0 ? 1 : (axis == 1 ? std::size_t(d[0]) : std::size_t(d[0]) * d[1]);
    std::vector<float> line(static_cast<std::size_t>(n));
    const int outer1 = d[(axis + 1) % 3], outer2 = d[(axis + 2) % 3];
    for (int b = 0; b < outer2; ++b)
        for (int a = 0; a < outer1; ++a) {
            int idx[3];
            idx[axis] = 0;
            idx[(axis + 1) % 3] = a;
            idx[(axis + 2) % 3] = b;
            const std::size_t base = (std::size_t(idx[2]) * d[1] + idx[1]) * d[0] + idx[0];
            for (int i = 0; i < n; ++i)
                line[std::size_t(i)] = f[base + i * stride];
            for (int i = 0; i < n; ++i) {
                float sum = 0;
                for (int k = -r; k <= r; ++k) {
                    const int j =
                        std::clamp(i + k, 0, n - 1);  // outside the crop: same as the edge (0)
                    sum += kernel[std::size_t(k + r)] * line[std::size_t(j)];
                }
                f[base + i * stride] = sum;
            }
        }
}

}  // namespace

Volume smoothedIndicator(const LabelMap& map, const std::vector<int>& labels, double sigma,
                         int margin) {
    const Grid& g = map.grid;
    const std::vector<bool> wanted = labelSet(labels);
    const IndexBox box = segmentBounds(map, wanted, labels);
    const std::array<int, 3>& lo = box.lo;
    const std::array<int, 3>& hi = box.hi;
    // The crop may extend past the map: the indicator is 0 there, and the surface stays closed.
    std::array<int, 3> start, dims;
    for (int a = 0; a < 3; ++a) {
        start[a] = lo[a] - margin;
        dims[a] = hi[a] - lo[a] + 1 + 2 * margin;
    }
    std::vector<float> f(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2], 0.0f);
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const int si = start[0] + i, sj = start[1] + j, sk = start[2] + k;
                if (si < 0 || sj < 0 || sk < 0 || si >= g.dims[0] || sj >= g.dims[1] ||
                    sk >= g.dims[2])
                    continue;
                if (map.carries(g.linearIndex(si, sj, sk), wanted))
                    f[(std::size_t(k) * dims[1] + j) * dims[0] + i] = 1.0f;
            }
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
        blurAxis(f, dims, axis, kernel);
    }
    Volume out;
    out.grid.dims = dims;
    out.grid.spacing = g.spacing;
    out.grid.direction = g.direction;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    out.voxels.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i)
        out.voxels[i] = int16_t(std::lround(std::clamp(f[i], 0.0f, 1.0f) * float(kIndicatorOne)));
    return out;
}

}  // namespace cv::seg
