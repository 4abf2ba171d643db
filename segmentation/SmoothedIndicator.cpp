#include "segmentation/SmoothedIndicator.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"
#include "core/Volume.h"
#include "segmentation/LabelOps.h"

namespace clearview::seg {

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
        freshVector<uint8_t>(static_cast<std::size_t>(dims[0]) * dims[1] * dims[2]);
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

// The Gaussian's taps for a standard deviation of s voxels, out to 3 s, summing to 1.
std::vector<float> gaussianKernel(double s) {
    const int r = std::max(1, int(std::ceil(3 * s)));
    std::vector<float> kernel(std::size_t(2 * r + 1));
    float sum = 0;
    for (int k = -r; k <= r; ++k)
        sum += kernel[std::size_t(k + r)] = float(std::exp(-0.5 * k * k / (s * s)));
    for (float& w : kernel)
        w /= sum;
    return kernel;
}

// The blurred field's surface is moved onto the label's own boundary (docs/RENDERING.md,
// 9.1). A Gaussian's 0.5 level cuts every convex bend short by about sigma^2 times the
// curvature: on 3 mm voxels a vessel of 3 mm loses half its volume, a thin gland more. The level
// at which the blurred field crosses the label's boundary is read off where the boundary is known:
// on every edge between an inside and an outside voxel centre, the level whose surface passes
// through the edge's midpoint (where the voxels' faces meet). Those levels are smoothed along the
// surface (a normalised Gaussian, twice the blur's width, so that the voxels' stairs do not come
// back), and every value is then raised to the power that takes its level to 0.5: the result is
// still 0 outside, 1 inside and smooth, its 0.5 surface hugs the label's faces at every scale, a
// thin vessel keeps its width and a large organ its volume.
constexpr float kLowestLevel = 0.01f, kHighestLevel = 0.99f;
constexpr float kAllInside = 1 - 1e-6f;

// The exponent g for which a^g + b^g = 1, a > b in (0, 1): the power that puts the 0.5 crossing
// of the trilinear field midway between two voxels holding a and b. The left side falls and is
// convex in g: Newton's steps from any start come to rest on the root from below.
double midpointExponent(double a, double b) {
    const double lo = std::log(0.5) / std::log(double(kLowestLevel)),
                 hi = std::log(0.5) / std::log(double(kHighestLevel));
    const double la = std::log(a), lb = std::log(b);
    auto phi = [&](double g) { return std::exp(g * la) + std::exp(g * lb) - 1; };
    if (phi(lo) <= 0)
        return lo;
    if (phi(hi) >= 0)
        return hi;
    double g = std::clamp(std::log(0.5) / std::log(0.5 * (a + b)), lo, hi);
    for (int n = 0; n < 40; ++n) {
        const double ea = std::exp(g * la), eb = std::exp(g * lb);
        const double step = (ea + eb - 1) / (ea * la + eb * lb);
        const double next = std::clamp(g - step, lo, hi);
        if (std::abs(next - g) <= 1e-4 * g)
            return next;
        g = next;
    }
    return g;
}

// The level (0..1 of the blurred field) at which its surface crosses the edge from the inside
// voxel (value a) to the outside one (b) at the midpoint.
float edgeLevel(float a, float b) {
    const double lo = 1e-6, hi = 1 - 1e-6;
    const double ca = std::clamp(double(a), lo, hi), cb = std::clamp(double(b), lo, hi);
    if (!(ca > cb))  // the blur never makes an inside voxel the lower one, save on float ties
        return std::clamp(0.5f * (a + b), kLowestLevel, kHighestLevel);
    return float(std::exp(std::log(0.5) / midpointExponent(ca, cb)));
}

// Moves the 0.5 surface of the blurred indicator `f` (dims `d`, the crop's label voxels `inside`)
// onto the label's boundary, in place; `sigma`: the blur's width per axis in voxels. The boundary
// edges end in the voxels from `from` to `to` (the label's box grown by one).
void levelToLabel(std::vector<float>& f, const std::vector<uint8_t>& inside,
                  const std::array<int, 3>& d, const std::array<int, 3>& from,
                  const std::array<int, 3>& to, const std::array<double, 3>& sigma,
                  Scratch& scratch) {
    const std::size_t nx = std::size_t(d[0]), plane = nx * std::size_t(d[1]);
    // The levels are smoothed on a grid twice as coarse along each axis where their Gaussian is
    // two voxels wide or more (it holds them as well there, at an eighth of the work), each
    // coarse voxel summing the fine ones it covers.
    std::array<int, 3> factor{}, cd{};
    for (int a = 0; a < 3; ++a) {
        factor[std::size_t(a)] = sigma[std::size_t(a)] >= 1 ? 2 : 1;
        cd[std::size_t(a)] = (d[a] + factor[std::size_t(a)] - 1) / factor[std::size_t(a)];
    }
    const std::size_t cnx = std::size_t(cd[0]), cplane = cnx * std::size_t(cd[1]);
    const std::size_t coarse = cplane * std::size_t(cd[2]);
    std::vector<float>& sums = scratch.floats(2, coarse);
    std::vector<float>& weights = scratch.floats(3, coarse);
    // The levels of the boundary edges each voxel ends (each edge counted at both its ends), into
    // the coarse voxel over it: each coarse slice from its own fine slices, in order, whatever
    // the threads.
    parallelFor(cd[2], f.size() * 6, [&](int c0, int c1) {
        for (int ck = c0; ck < c1; ++ck) {
            std::fill_n(sums.begin() + long(std::size_t(ck) * cplane), cplane, 0.0f);
            std::fill_n(weights.begin() + long(std::size_t(ck) * cplane), cplane, 0.0f);
            for (int k = std::max(ck * factor[2], from[2]);
                 k < std::min(to[2] + 1, (ck + 1) * factor[2]); ++k)
                for (int j = from[1]; j <= to[1]; ++j)
                    for (int i = from[0]; i <= to[0]; ++i) {
                        const std::size_t n = std::size_t(k) * plane + std::size_t(j) * nx + i;
                        float sum = 0, weight = 0;
                        const int at[3] = {i, j, k};
                        const std::size_t step[3] = {1, nx, plane};
                        for (int a = 0; a < 3; ++a)
                            for (int side : {-1, 1}) {
                                const int q = at[a] + side;
                                if (q < 0 || q >= d[a])
                                    continue;
                                const std::size_t m = side < 0 ? n - step[a] : n + step[a];
                                if (inside[n] == inside[m])
                                    continue;
                                sum += inside[n] ? edgeLevel(f[n], f[m]) : edgeLevel(f[m], f[n]);
                                weight += 1;
                            }
                        if (weight == 0)
                            continue;
                        const std::size_t c = std::size_t(ck) * cplane +
                                              std::size_t(j / factor[1]) * cnx +
                                              std::size_t(i / factor[0]);
                        sums[c] += sum;
                        weights[c] += weight;
                    }
        }
    });
    double allSums = 0, allWeights = 0;
    for (std::size_t n = 0; n < coarse; ++n) {
        allSums += sums[n];
        allWeights += weights[n];
    }
    if (allWeights == 0)
        return;  // no boundary inside the crop: nothing to level
    const float meanLevel = float(allSums / allWeights);
    std::vector<float>& other = scratch.floats(1, coarse);
    for (int axis = 0; axis < 3; ++axis) {
        if (!(sigma[std::size_t(axis)] > 0))
            continue;
        const std::vector<float> kernel =
            gaussianKernel(2 * sigma[std::size_t(axis)] / factor[std::size_t(axis)]);
        blurAxis(sums, other, cd, axis, kernel);
        sums.swap(other);
        blurAxis(weights, other, cd, axis, kernel);
        weights.swap(other);
    }
    // Far from every boundary edge the weights fade and the segment's mean level takes over:
    // there the field is near 0 or 1, on the same side of any level.
    constexpr float kFade = 1e-4f;
    const float log05 = std::log(0.5f);
    // Where a fine voxel lies on the coarse grid: its coarse voxel's centre is the middle of the
    // fine ones it covers.
    auto onCoarse = [&](int i, int a, int& c0, float& w) {
        const float p = factor[std::size_t(a)] == 1 ? float(i) : (i + 0.5f) / 2 - 0.5f;
        const float cp = std::clamp(p, 0.0f, float(cd[std::size_t(a)] - 1));
        c0 = std::min(int(cp), std::max(cd[std::size_t(a)] - 2, 0));
        w = cd[std::size_t(a)] > 1 ? cp - float(c0) : 0.0f;
    };
    parallelFor(d[2], f.size(), [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < d[1]; ++j)
                for (int i = 0; i < d[0]; ++i) {
                    const std::size_t n = std::size_t(k) * plane + std::size_t(j) * nx + i;
                    const float v = f[n];
                    // Inside, the blur leaves 1 to float rounding: a power leaves it there.
                    if (!(v > 0) || !(v < kAllInside))
                        continue;
                    int c[3];
                    float w[3];
                    onCoarse(i, 0, c[0], w[0]);
                    onCoarse(j, 1, c[1], w[1]);
                    onCoarse(k, 2, c[2], w[2]);
                    float s = 0, wt = 0;
                    for (int q = 0; q < 8; ++q) {
                        const int di = q & 1, dj = (q >> 1) & 1, dk = (q >> 2) & 1;
                        const float g = (di ? w[0] : 1 - w[0]) * (dj ? w[1] : 1 - w[1]) *
                                        (dk ? w[2] : 1 - w[2]);
                        if (g == 0)
                            continue;
                        const std::size_t m = std::size_t(c[2] + dk) * cplane +
                                              std::size_t(c[1] + dj) * cnx + std::size_t(c[0] + di);
                        s += g * sums[m];
                        wt += g * weights[m];
                    }
                    const float level = std::clamp((s + kFade * meanLevel) / (wt + kFade),
                                                   kLowestLevel, kHighestLevel);
                    f[n] = std::exp(std::log(v) * (log05 / std::log(level)));
                }
    });
}

// What is left is a small shortfall where the label is rough or a voxel or two thin (its corners
// stand out of any smooth surface through its faces' midpoints): the whole segment's level is
// then set so that the trilinear field's region at or above it holds the label's voxel count.
// The region is counted cell by cell (the cubes between eight voxel centres): a cell wholly above
// the level is one voxel's volume, one the surface may cross the share of 4 x 4 x 4 points of it
// above the level. The points' values are counted once into a fine histogram over the levels
// sought, from which every level's volume is read.
constexpr float kLowestVolumeLevel = 0.25f, kHighestVolumeLevel = 0.75f;
constexpr int kVolumeBins = 4096;

// Sets the level of the whole field `u` so that its region at or above 0.5 holds `voxels` voxels.
void matchVolume(std::vector<float>& u, const std::array<int, 3>& d, double voxels) {
    if (d[0] < 2 || d[1] < 2 || d[2] < 2)
        return;
    const std::size_t nx = std::size_t(d[0]), plane = nx * std::size_t(d[1]);
    constexpr float kBinWidth = (kHighestVolumeLevel - kLowestVolumeLevel) / kVolumeBins;
    // Per slice of cells: how many points lie in each bin, how many above the highest level
    // (a cell wholly above it counts its 64), in whole numbers: the same sums whatever the threads.
    std::vector<std::vector<uint32_t>> bins(std::size_t(d[2] - 1));
    std::vector<uint64_t> above(std::size_t(d[2] - 1), 0);
    parallelFor(d[2] - 1, u.size() * 2, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k) {
            std::vector<uint32_t>& b = bins[std::size_t(k)];
            uint64_t& up = above[std::size_t(k)];
            for (int j = 0; j + 1 < d[1]; ++j)
                for (int i = 0; i + 1 < d[0]; ++i) {
                    const std::size_t n = std::size_t(k) * plane + std::size_t(j) * nx + i;
                    float v[8];
                    for (int q = 0; q < 8; ++q)
                        v[q] =
                            u[n + ((q & 1) ? 1 : 0) + ((q & 2) ? nx : 0) + ((q & 4) ? plane : 0)];
                    const auto [lo, hi] = std::minmax_element(v, v + 8);
                    if (*lo >= kHighestVolumeLevel) {
                        up += 64;
                        continue;
                    }
                    if (*hi < kLowestVolumeLevel)
                        continue;
                    if (b.empty())
                        b.assign(kVolumeBins, 0);
                    for (int z = 0; z < 4; ++z) {
                        const float w = (z + 0.5f) / 4;
                        float e[4];  // along z, at the four (x, y) corners
                        for (int q = 0; q < 4; ++q)
                            e[q] = v[q] + w * (v[q + 4] - v[q]);
                        for (int y = 0; y < 4; ++y) {
                            const float t = (y + 0.5f) / 4;
                            const float a = e[0] + t * (e[2] - e[0]), c = e[1] + t * (e[3] - e[1]);
                            for (int x = 0; x < 4; ++x) {
                                const float p = a + ((x + 0.5f) / 4) * (c - a);
                                if (p >= kHighestVolumeLevel)
                                    ++up;
                                else if (p >= kLowestVolumeLevel)
                                    ++b[std::size_t(
                                        std::min(kVolumeBins - 1,
                                                 int((p - kLowestVolumeLevel) / kBinWidth)))];
                            }
                        }
                    }
                }
        }
    });
    std::vector<uint64_t> histogram(kVolumeBins, 0);
    uint64_t points = 0;
    for (std::size_t k = 0; k < bins.size(); ++k) {
        points += above[k];
        for (std::size_t n = 0; n < bins[k].size(); ++n)
            histogram[n] += bins[k][n];
    }
    // From the highest level down, the volume grows: the level where it reaches the label's.
    const double target = voxels * 64;
    float level = kHighestVolumeLevel;  // where more than enough lies above the highest already
    if (double(points) < target) {
        level = kLowestVolumeLevel;  // where even the lowest falls short
        double count = double(points);
        for (int n = kVolumeBins - 1; n >= 0; --n) {
            const double inBin = double(histogram[std::size_t(n)]), next = count + inBin;
            if (next >= target) {
                // Within the bin, as if its points were spread evenly across it.
                level = float(kLowestVolumeLevel + (n + 1 - (target - count) / inBin) * kBinWidth);
                break;
            }
            count = next;
        }
    }
    if (level == 0.5f)
        return;
    const float power = std::log(0.5f) / std::log(level);
    parallelFor(d[2], u.size(), [&](int k0, int k1) {
        for (std::size_t n = std::size_t(k0) * plane; n < std::size_t(k1) * plane; ++n)
            if (u[n] > 0 && u[n] < 1)
                u[n] = std::pow(u[n], power);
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
    std::array<double, 3> widths{};
    for (int axis = 0; axis < 3; ++axis) {
        const double s = std::min(sigma, (hi[axis] - lo[axis] + 1) / 4.0);
        if (!(s > 0))
            continue;
        widths[std::size_t(axis)] = s;
        blurAxis(f, other, dims, axis, gaussianKernel(s));
        f.swap(other);
    }
    std::array<int, 3> from, to;
    for (int a = 0; a < 3; ++a) {
        from[std::size_t(a)] = std::max(0, margin - 1);
        to[std::size_t(a)] = std::min(dims[a] - 1, dims[a] - margin);
    }
    levelToLabel(f, inside, dims, from, to, widths, scratch);
    matchVolume(f, dims, double(std::count(inside.begin(), inside.end(), uint8_t(1))));
    Volume out;
    out.grid.dims = dims;
    out.grid.spacing = g.spacing;
    out.grid.direction = g.direction;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    out.voxels = freshVector<int16_t>(f.size());
    parallelFor(dims[2], f.size(), [&](int k0, int k1) {
        const std::size_t plane = std::size_t(dims[0]) * dims[1];
        for (std::size_t n = std::size_t(k0) * plane; n < std::size_t(k1) * plane; ++n)
            out.voxels[n] =
                int16_t(std::lround(std::clamp(f[n], 0.0f, 1.0f) * float(kIndicatorOne)));
    });
    return out;
}

}  // namespace clearview::seg
