#include "segmentation/SignedDistance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/data/Error.h"
#include "segmentation/LabelOps.h"

namespace cv::seg {

namespace {

constexpr float kFar = 1e20f;

// In place along one line: f(x) <- min_q ((x - q) * s)^2 + f(q), the squared distance transform.
void edt1d(std::vector<float>& f, int n, float s, std::vector<float>& d, std::vector<int>& v,
           std::vector<float>& z) {
    int k = 0;
    v[0] = 0;
    z[0] = -std::numeric_limits<float>::infinity();
    z[1] = std::numeric_limits<float>::infinity();
    auto at = [&](int q) { return float(q) * s; };
    for (int q = 1; q < n; ++q) {
        if (f[std::size_t(q)] >= kFar)
            continue;  // no site here
        while (true) {
            if (f[std::size_t(v[std::size_t(k)])] >= kFar) {  // the envelope holds no site yet
                v[std::size_t(k)] = q;
                break;
            }
            const int p = v[std::size_t(k)];
            const float sq =
                ((f[std::size_t(q)] + at(q) * at(q)) - (f[std::size_t(p)] + at(p) * at(p))) /
                (2 * (at(q) - at(p)));
            if (sq <= z[std::size_t(k)]) {
                if (k == 0) {
                    v[0] = q;
                    break;
                }
                --k;
                continue;
            }
            ++k;
            v[std::size_t(k)] = q;
            z[std::size_t(k)] = sq;
            z[std::size_t(k) + 1] = std::numeric_limits<float>::infinity();
            break;
        }
    }
    if (f[std::size_t(v[0])] >= kFar)
        return;  // no site on this line: all stay far
    k = 0;
    for (int q = 0; q < n; ++q) {
        while (z[std::size_t(k) + 1] < at(q))
            ++k;
        const int p = v[std::size_t(k)];
        d[std::size_t(q)] = (at(q) - at(p)) * (at(q) - at(p)) + f[std::size_t(p)];
    }
    for (int q = 0; q < n; ++q)
        f[std::size_t(q)] = d[std::size_t(q)];
}

// Squared distance (mm^2) from every voxel to the nearest voxel where `site` holds.
std::vector<float> squaredDistance(const std::vector<bool>& site, const std::array<int, 3>& dims,
                                   const Vec3& spacing) {
    std::vector<float> f(site.size());
    for (std::size_t i = 0; i < site.size(); ++i)
        f[i] = site[i] ? 0.0f : kFar;
    const int longest = std::max({dims[0], dims[1], dims[2]});
    std::vector<float> line(static_cast<std::size_t>(longest)),
        d(static_cast<std::size_t>(longest)), z(static_cast<std::size_t>(longest) + 1);
    std::vector<int> v(static_cast<std::size_t>(longest));
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        const std::size_t stride = axis == 0   ? 1
                                   : axis == 1 ? std::size_t(dims[0])
                                               : std::size_t(dims[0]) * dims[1];
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (int b = 0; b < dims[a2]; ++b)
            for (int a = 0; a < dims[a1]; ++a) {
                std::array<int, 3> idx{};
                idx[axis] = 0;
                idx[a1] = a;
                idx[a2] = b;
                const std::size_t base =
                    (std::size_t(idx[2]) * dims[1] + idx[1]) * dims[0] + idx[0];
                for (int i = 0; i < n; ++i)
                    line[std::size_t(i)] = f[base + i * stride];
                edt1d(line, n, float(spacing[axis]), d, v, z);
                for (int i = 0; i < n; ++i)
                    f[base + i * stride] = line[std::size_t(i)];
            }
    }
    return f;
}

}  // namespace

std::optional<double> SignedDistanceField::at(Vec3 lps) const {
    const Vec3 p = grid.lpsToIndex(lps);
    for (int a = 0; a < 3; ++a)
        if (!(p[a] >= 0 && p[a] <= grid.dims[a] - 1))
            return std::nullopt;
    int i0[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        i0[a] = std::min(int(p[a]), std::max(grid.dims[a] - 2, 0));
        f[a] = p[a] - i0[a];
    }
    double r = 0;
    for (int n = 0; n < 8; ++n) {
        const int di = n & 1, dj = (n >> 1) & 1, dk = (n >> 2) & 1;
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        if (w == 0)
            continue;
        const int i = std::min(i0[0] + di, grid.dims[0] - 1),
                  j = std::min(i0[1] + dj, grid.dims[1] - 1),
                  k = std::min(i0[2] + dk, grid.dims[2] - 1);
        r += w * mm[grid.linearIndex(i, j, k)];
    }
    return r;
}

SignedDistanceField signedDistance(const LabelMap& map, const std::vector<int>& labels,
                                   double marginMm) {
    const Grid& g = map.grid;
    const std::vector<bool> wanted = labelSet(labels);
    const IndexBox box = segmentBounds(map, wanted, labels);
    const std::array<int, 3>& lo = box.lo;
    const std::array<int, 3>& hi = box.hi;
    SignedDistanceField out;
    out.marginMm = marginMm;
    std::array<int, 3> start{}, dims{};
    for (int a = 0; a < 3; ++a) {
        const int m = int(std::ceil(marginMm / g.spacing[a]));
        start[a] = lo[a] - m;
        dims[a] = hi[a] - lo[a] + 1 + 2 * m;
    }
    out.grid = g;
    out.grid.dims = dims;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    const std::size_t count = out.grid.voxelCount();
    std::vector<bool> inside(count, false), outside(count, true);
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const int si = start[0] + i, sj = start[1] + j, sk = start[2] + k;
                if (si < 0 || sj < 0 || sk < 0 || si >= g.dims[0] || sj >= g.dims[1] ||
                    sk >= g.dims[2])
                    continue;
                const std::size_t t = out.grid.linearIndex(i, j, k);
                if (map.carries(g.linearIndex(si, sj, sk), wanted)) {
                    inside[t] = true;
                    outside[t] = false;
                }
            }
    const std::vector<float> toInside = squaredDistance(inside, dims, g.spacing);
    const std::vector<float> toOutside = squaredDistance(outside, dims, g.spacing);
    // The surface lies halfway between an inside and an outside voxel centre.
    const float half = float(0.5 * std::min({g.spacing.x, g.spacing.y, g.spacing.z}));
    out.mm.resize(count);
    for (std::size_t t = 0; t < count; ++t)
        out.mm[t] = inside[t] ? -(std::sqrt(toOutside[t]) - half) : std::sqrt(toInside[t]) - half;
    return out;
}

}  // namespace cv::seg
