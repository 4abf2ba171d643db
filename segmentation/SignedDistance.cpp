#include "segmentation/SignedDistance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/data/Error.h"
#include "io/data/FreshMemory.h"
#include "segmentation/DistanceTransform.h"
#include "segmentation/LabelOps.h"
#include "segmentation/Parallel.h"
#include "segmentation/SmoothedIndicator.h"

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
        // From the whole number of voxels between them: the same on any crop of the line.
        const float dq = float(q - p) * s;
        d[std::size_t(q)] = dq * dq + f[std::size_t(p)];
    }
    for (int q = 0; q < n; ++q)
        f[std::size_t(q)] = d[std::size_t(q)];
}

}  // namespace

// Lines are independent: each is worked by the same edt1d() whichever thread takes it. Along y
// and z, lines are taken kBlock at a time (neighbours in x) so that reading and writing them
// touches whole cache lines.
void squaredDistance(const std::vector<uint8_t>& site, uint8_t siteValue,
                     const std::array<int, 3>& dims, const Vec3& spacing, std::vector<float>& f) {
    constexpr int kBlock = 16;
    const std::size_t nx = std::size_t(dims[0]), plane = nx * std::size_t(dims[1]);
    parallelFor(dims[2], f.size(), [&](int k0, int k1) {
        for (std::size_t i = std::size_t(k0) * plane; i < std::size_t(k1) * plane; ++i)
            f[i] = site[i] == siteValue ? 0.0f : kFar;
    });
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        const std::size_t stride = axis == 0 ? 1 : axis == 1 ? nx : plane;
        // Lines along `axis`: the outer loop runs over z (for x and y) or y (for z).
        const int outer = axis == 2 ? dims[1] : dims[2];
        parallelFor(outer, f.size() * 8, [&](int o0, int o1) {
            std::vector<float> lines(std::size_t(kBlock) * std::size_t(n)),
                d(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(n) + 1),
                line(static_cast<std::size_t>(n));
            std::vector<int> v(static_cast<std::size_t>(n));
            auto solve = [&](std::vector<float>& l) {
                // A line all sites stays 0, one without any stays far: nothing to do.
                bool zero = true, far = true;
                for (int q = 0; q < n && (zero || far); ++q) {
                    zero = zero && l[std::size_t(q)] == 0.0f;
                    far = far && l[std::size_t(q)] >= kFar;
                }
                if (zero || far)
                    return false;
                edt1d(l, n, float(spacing[axis]), d, v, z);
                return true;
            };
            for (int o = o0; o < o1; ++o) {
                if (axis == 0) {
                    // Along x the sites are all 0: the nearest one in the row, from two sweeps,
                    // is what edt1d() would give.
                    const float sx = float(spacing.x);
                    for (int j = 0; j < dims[1]; ++j) {
                        float* p = f.data() + std::size_t(o) * plane + std::size_t(j) * nx;
                        int last = -1;
                        for (int q = 0; q < n; ++q) {
                            if (p[q] == 0.0f)
                                last = q;
                            line[std::size_t(q)] = last < 0 ? kFar : float(q - last) * sx;
                        }
                        if (last < 0)
                            continue;  // no site in the row: all stay far
                        int next = -1;
                        for (int q = n - 1; q >= 0; --q) {
                            if (p[q] == 0.0f)
                                next = q;
                            float dq = line[std::size_t(q)];
                            if (next >= 0)
                                dq = std::min(dq, float(next - q) * sx);
                            p[q] = dq * dq;
                        }
                    }
                    continue;
                }
                // Lines at x = i0..i0+kBlock-1 of row (axis 1: slice o; axis 2: row j = o).
                const int width = dims[0];
                for (int i0 = 0; i0 < width; i0 += kBlock) {
                    const int m = std::min(kBlock, width - i0);
                    const std::size_t base =
                        (axis == 1 ? std::size_t(o) * plane : std::size_t(o) * nx) +
                        std::size_t(i0);
                    for (int q = 0; q < n; ++q) {
                        const float* p = f.data() + base + std::size_t(q) * stride;
                        for (int c = 0; c < m; ++c)
                            lines[std::size_t(c) * std::size_t(n) + std::size_t(q)] = p[c];
                    }
                    bool changed[kBlock] = {};
                    for (int c = 0; c < m; ++c) {
                        float* l = lines.data() + std::size_t(c) * std::size_t(n);
                        std::copy(l, l + n, line.begin());
                        changed[c] = solve(line);
                        if (changed[c])
                            std::copy(line.begin(), line.end(), l);
                    }
                    for (int q = 0; q < n; ++q) {
                        float* p = f.data() + base + std::size_t(q) * stride;
                        for (int c = 0; c < m; ++c)
                            if (changed[c])
                                p[c] = lines[std::size_t(c) * std::size_t(n) + std::size_t(q)];
                    }
                }
            }
        });
    }
}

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

FieldCrop distanceFieldCrop(const Grid& map, const IndexBox& box, double marginMm) {
    FieldCrop c;
    for (int a = 0; a < 3; ++a) {
        const int m = int(std::ceil(marginMm / map.spacing[a]));
        // Past the map's edges every voxel is outside: one of them gives the edge as a surface
        // (and the values of a crop over the whole margin, to float rounding), more give nothing.
        c.start[a] = std::max(box.lo[a] - m, -1);
        c.dims[a] = std::min(box.hi[a] + m, map.dims[a]) - c.start[a] + 1;
    }
    return c;
}

SignedDistanceField signedDistance(const LabelMap& map, const std::vector<int>& labels,
                                   double marginMm) {
    return signedDistance(map, labelExtents(map), labels, marginMm);
}

SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels, double marginMm) {
    Scratch scratch;
    return signedDistance(map, extents, labels, scratch, marginMm);
}

SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels, Scratch& scratch,
                                   double marginMm) {
    const Grid& g = map.grid;
    const IndexBox box = segmentBounds(map, extents, labels);
    const std::array<int, 3>& lo = box.lo;
    const std::array<int, 3>& hi = box.hi;
    SignedDistanceField out;
    out.marginMm = marginMm;
    const auto [start, dims] = distanceFieldCrop(g, box, marginMm);
    out.grid = g;
    out.grid.dims = dims;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    const std::size_t count = out.grid.voxelCount();
    std::vector<uint8_t>& inside = scratch.zeros(0, count);
    cropIndicator(map, labels, start, dims, inside);
    // Squared mm to the nearest inside voxel; turned into the field's values in place below.
    std::vector<float> mm = io::freshVector<float>(count);
    squaredDistance(inside, 1, dims, g.spacing, mm);
    // Inside voxels lie in the segment's box, and the nearest outside voxel centre to one lies in
    // the box grown by a voxel (its shell is all outside): the distance to outside is made there.
    std::array<int, 3> in0{}, inDims{};
    for (int a = 0; a < 3; ++a) {
        in0[a] = std::max(0, lo[a] - 1 - start[a]);
        inDims[a] = std::min(dims[a], hi[a] + 2 - start[a]) - in0[a];
    }
    std::vector<uint8_t>& core =
        scratch.zeros(1, static_cast<std::size_t>(inDims[0]) * inDims[1] * inDims[2]);
    for (int k = 0; k < inDims[2]; ++k)
        for (int j = 0; j < inDims[1]; ++j)
            std::copy_n(inside.begin() + long(out.grid.linearIndex(in0[0], in0[1] + j, in0[2] + k)),
                        inDims[0],
                        core.begin() + long((std::size_t(k) * inDims[1] + j) * inDims[0]));
    std::vector<float>& toOutside = scratch.floats(0, core.size());
    squaredDistance(core, 0, inDims, g.spacing, toOutside);
    // The surface lies halfway between an inside and an outside voxel centre.
    const float half = float(0.5 * std::min({g.spacing.x, g.spacing.y, g.spacing.z}));
    parallelFor(dims[2], count, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < dims[1]; ++j) {
                const std::size_t row = out.grid.linearIndex(0, j, k);
                for (int i = 0; i < dims[0]; ++i) {
                    const std::size_t t = row + std::size_t(i);
                    if (!inside[t]) {
                        mm[t] = std::sqrt(mm[t]) - half;
                        continue;
                    }
                    const std::size_t c =
                        (std::size_t(k - in0[2]) * inDims[1] + std::size_t(j - in0[1])) *
                            inDims[0] +
                        std::size_t(i - in0[0]);
                    mm[t] = -(std::sqrt(toOutside[c]) - half);
                }
            }
    });
    out.mm = std::move(mm);
    return out;
}

}  // namespace cv::seg
