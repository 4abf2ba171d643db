#include "segmentation/SignedDistance.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"
#include "segmentation/DistanceTransform.h"
#include "segmentation/LabelOps.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::seg {

namespace {

constexpr float kFar = 1e20f;

// In place along one line: f(x) <- min_q ((x - q) * s)^2 + f(q), the squared distance transform,
// and site(x) <- site(q) of that q (which site is nearest).
void edt1d(float* f, int32_t* site, int n, float s, float* d, int32_t* dSite, int* v, float* z) {
    int k = 0;
    v[0] = 0;
    z[0] = -std::numeric_limits<float>::infinity();
    z[1] = std::numeric_limits<float>::infinity();
    auto at = [&](int q) { return float(q) * s; };
    for (int q = 1; q < n; ++q) {
        if (f[q] >= kFar)
            continue;  // no site here
        while (true) {
            if (f[v[k]] >= kFar) {  // the envelope holds no site yet
                v[k] = q;
                break;
            }
            const int p = v[k];
            const float sq =
                ((f[q] + at(q) * at(q)) - (f[p] + at(p) * at(p))) / (2 * (at(q) - at(p)));
            if (sq <= z[k]) {
                if (k == 0) {
                    v[0] = q;
                    break;
                }
                --k;
                continue;
            }
            ++k;
            v[k] = q;
            z[k] = sq;
            z[k + 1] = std::numeric_limits<float>::infinity();
            break;
        }
    }
    if (f[v[0]] >= kFar)
        return;  // no site on this line: all stay far
    k = 0;
    for (int q = 0; q < n; ++q) {
        while (z[k + 1] < at(q))
            ++k;
        const int p = v[k];
        // From the whole number of voxels between them: the same on any crop of the line.
        const float dq = float(q - p) * s;
        d[q] = dq * dq + f[p];
        dSite[q] = site[p];
    }
    std::copy(d, d + n, f);
    std::copy(dSite, dSite + n, site);
}

// Squared distance (mm^2) from every voxel to the nearest voxel that is a site (site[i] >= 0),
// into `f`, and that site's number into `site` (in place). Lines are independent: each is worked
// by the same edt1d() whichever thread takes it. Along y and z, lines are taken kBlock at a time
// (neighbours in x) so that reading and writing them touches whole cache lines.
void nearestSites(const std::array<int, 3>& dims, const Vec3& spacing, std::vector<float>& f,
                  std::vector<int32_t>& site) {
    constexpr int kBlock = 16;
    const std::size_t nx = std::size_t(dims[0]), plane = nx * std::size_t(dims[1]);
    parallelFor(dims[2], f.size(), [&](int k0, int k1) {
        for (std::size_t i = std::size_t(k0) * plane; i < std::size_t(k1) * plane; ++i)
            f[i] = site[i] >= 0 ? 0.0f : kFar;
    });
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        const std::size_t stride = axis == 0 ? 1 : axis == 1 ? nx : plane;
        // Lines along `axis`: the outer loop runs over z (for x and y) or y (for z).
        const int outer = axis == 2 ? dims[1] : dims[2];
        parallelFor(outer, f.size() * 8, [&](int o0, int o1) {
            const std::size_t len = std::size_t(n);
            std::vector<float> lines(std::size_t(kBlock) * len), d(len), z(len + 1), line(len);
            std::vector<int32_t> lineSites(std::size_t(kBlock) * len), dSite(len), oneSite(len);
            std::vector<int> v(len);
            for (int o = o0; o < o1; ++o) {
                if (axis == 0) {
                    // Along x the sites are all 0: the nearest one in the row, from two sweeps,
                    // is what edt1d() would give (the nearer of the two; the earlier on a tie).
                    const float sx = float(spacing.x);
                    for (int j = 0; j < dims[1]; ++j) {
                        const std::size_t row = std::size_t(o) * plane + std::size_t(j) * nx;
                        float* p = f.data() + row;
                        int32_t* s = site.data() + row;
                        int last = -1;
                        for (int q = 0; q < n; ++q) {
                            if (p[q] == 0.0f)
                                last = q;
                            line[std::size_t(q)] = last < 0 ? kFar : float(q - last) * sx;
                            oneSite[std::size_t(q)] = last < 0 ? -1 : s[last];
                        }
                        if (last < 0)
                            continue;  // no site in the row: all stay far
                        int next = -1;
                        for (int q = n - 1; q >= 0; --q) {
                            if (p[q] == 0.0f)
                                next = q;
                            float dq = line[std::size_t(q)];
                            int32_t nearest = oneSite[std::size_t(q)];
                            if (next >= 0 && float(next - q) * sx < dq) {
                                dq = float(next - q) * sx;
                                nearest = s[next];
                            }
                            line[std::size_t(q)] = dq;
                            oneSite[std::size_t(q)] = nearest;
                        }
                        for (int q = 0; q < n; ++q) {
                            p[q] = line[std::size_t(q)] * line[std::size_t(q)];
                            s[q] = oneSite[std::size_t(q)];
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
                        const std::size_t at = base + std::size_t(q) * stride;
                        for (int c = 0; c < m; ++c) {
                            lines[std::size_t(c) * len + std::size_t(q)] = f[at + std::size_t(c)];
                            lineSites[std::size_t(c) * len + std::size_t(q)] =
                                site[at + std::size_t(c)];
                        }
                    }
                    bool changed[kBlock] = {};
                    for (int c = 0; c < m; ++c) {
                        float* l = lines.data() + std::size_t(c) * len;
                        // A line all sites stays 0, one without any stays far: nothing to do.
                        bool zero = true, far = true;
                        for (int q = 0; q < n && (zero || far); ++q) {
                            zero = zero && l[q] == 0.0f;
                            far = far && l[q] >= kFar;
                        }
                        if (zero || far)
                            continue;
                        edt1d(l, lineSites.data() + std::size_t(c) * len, n, float(spacing[axis]),
                              d.data(), dSite.data(), v.data(), z.data());
                        changed[c] = true;
                    }
                    for (int q = 0; q < n; ++q) {
                        const std::size_t at = base + std::size_t(q) * stride;
                        for (int c = 0; c < m; ++c)
                            if (changed[c]) {
                                f[at + std::size_t(c)] =
                                    lines[std::size_t(c) * len + std::size_t(q)];
                                site[at + std::size_t(c)] =
                                    lineSites[std::size_t(c) * len + std::size_t(q)];
                            }
                    }
                }
            }
        });
    }
}

// A point where the segment's surface crosses an edge between two voxel centres, in the field's
// index space scaled to mm (i * spacing.x, j * spacing.y, k * spacing.z: the grid's rotation
// leaves distances as they are), with the surface's unit normal there.
struct Crossing {
    float x, y, z;
    float nx, ny, nz;
};

// The distance (mm) from p to the patch of surface a crossing stands for: a disc in the plane
// through it across its normal, as wide as the crossings lie apart (about a voxel).
float patchDistance(const Crossing& c, float px, float py, float pz, float radius) {
    const float vx = px - c.x, vy = py - c.y, vz = pz - c.z;
    const float along = vx * c.nx + vy * c.ny + vz * c.nz;
    const float across2 = std::max(0.0f, vx * vx + vy * vy + vz * vz - along * along);
    const float past = std::max(0.0f, std::sqrt(across2) - radius);
    return std::sqrt(along * along + past * past);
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
    const Volume indicator = smoothedIndicator(map, extents, labels, scratch);
    return signedDistance(map, extents, labels, indicator, scratch, marginMm);
}

SignedDistanceField signedDistance(const LabelMap& map, const LabelExtents& extents,
                                   const std::vector<int>& labels, const Volume& indicator,
                                   Scratch& scratch, double marginMm) {
    const Grid& g = map.grid;
    const IndexBox box = segmentBounds(map, extents, labels);
    SignedDistanceField out;
    out.marginMm = marginMm;
    // Named, not a structured binding: the lambdas below capture `dims`, which clang 14 (the
    // tidy check's) does not allow of a binding.
    const FieldCrop crop = distanceFieldCrop(g, box, marginMm);
    const auto& start = crop.start;
    const auto& dims = crop.dims;
    out.grid = g;
    out.grid.dims = dims;
    out.grid.origin = g.indexToLps({double(start[0]), double(start[1]), double(start[2])});
    const std::size_t count = out.grid.voxelCount();
    const Vec3 sp = g.spacing;
    const std::size_t nx = std::size_t(dims[0]), plane = nx * std::size_t(dims[1]);

    // The indicator's crop within the field's (it may reach past it, beyond the map's edges).
    const Grid& ig = indicator.grid;
    const Vec3 io = g.lpsToIndex(ig.origin);
    const std::array<int, 3> shift{int(std::lround(io.x)) - start[0],
                                   int(std::lround(io.y)) - start[1],
                                   int(std::lround(io.z)) - start[2]};
    const double level = 0.5 * kIndicatorOne;
    const std::vector<int16_t>& u = indicator.voxels;
    auto inField = [&](int i, int j, int k) {
        return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
    };
    // Inside: where the surface encloses the voxel centre.
    std::vector<uint8_t>& inside = scratch.zeros(0, count);
    parallelFor(ig.dims[2], u.size(), [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < ig.dims[1]; ++j)
                for (int i = 0; i < ig.dims[0]; ++i)
                    if (u[ig.linearIndex(i, j, k)] >= level &&
                        inField(i + shift[0], j + shift[1], k + shift[2]))
                        inside[out.grid.linearIndex(i + shift[0], j + shift[1], k + shift[2])] = 1;
    });

    // The surface's crossings of the edges between voxel centres, each with the voxels at its
    // ends that lie in the field (the sites of the distance transform), slice by slice in order.
    const std::size_t inx = std::size_t(ig.dims[0]), iplane = inx * std::size_t(ig.dims[1]);
    auto gradient = [&](int i, int j, int k, int a) {
        const int at[3] = {i, j, k};
        const std::size_t step[3] = {1, inx, iplane};
        const std::size_t n = ig.linearIndex(i, j, k);
        const int lo = std::max(at[a] - 1, 0), hi = std::min(at[a] + 1, ig.dims[a] - 1);
        if (lo == hi)
            return 0.0;
        const std::size_t m0 = n - std::size_t(at[a] - lo) * step[a],
                          m1 = n + std::size_t(hi - at[a]) * step[a];
        return (double(u[m1]) - double(u[m0])) / ((hi - lo) * sp[a]);
    };
    struct Ends {
        std::vector<Crossing> crossings;
        std::vector<std::pair<std::size_t, uint32_t>> sites;  // (field voxel, crossing in slice)
    };
    std::vector<Ends> perSlice(std::size_t(ig.dims[2]));
    parallelFor(ig.dims[2], u.size() * 3, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k) {
            Ends& e = perSlice[std::size_t(k)];
            for (int j = 0; j < ig.dims[1]; ++j)
                for (int i = 0; i < ig.dims[0]; ++i) {
                    const int at[3] = {i, j, k};
                    const std::size_t n = ig.linearIndex(i, j, k);
                    const double v0 = u[n];
                    for (int a = 0; a < 3; ++a) {
                        if (at[a] + 1 >= ig.dims[a])
                            continue;
                        const std::size_t m = n + (a == 0 ? 1 : a == 1 ? inx : iplane);
                        const double v1 = u[m];
                        if ((v0 >= level) == (v1 >= level))
                            continue;
                        const double t = (level - v0) / (v1 - v0);
                        double p[3] = {double(i), double(j), double(k)};
                        p[a] += t;
                        int far[3] = {i, j, k};
                        far[a] += 1;
                        // The normal: the field's gradient, from the two ends, pointing out.
                        double gn[3];
                        for (int b = 0; b < 3; ++b)
                            gn[b] = -((1 - t) * gradient(i, j, k, b) +
                                      t * gradient(far[0], far[1], far[2], b));
                        const double len = std::sqrt(gn[0] * gn[0] + gn[1] * gn[1] + gn[2] * gn[2]);
                        if (!(len > 0)) {
                            for (double& c : gn)
                                c = 0;
                            gn[a] = v1 < v0 ? 1 : -1;
                        } else {
                            for (double& c : gn)
                                c /= len;
                        }
                        const auto id = uint32_t(e.crossings.size());
                        e.crossings.push_back({float((p[0] + shift[0]) * sp.x),
                                               float((p[1] + shift[1]) * sp.y),
                                               float((p[2] + shift[2]) * sp.z), float(gn[0]),
                                               float(gn[1]), float(gn[2])});
                        for (const int* end : {at, static_cast<const int*>(far)}) {
                            const int fi = end[0] + shift[0], fj = end[1] + shift[1],
                                      fk = end[2] + shift[2];
                            if (inField(fi, fj, fk))
                                e.sites.emplace_back(out.grid.linearIndex(fi, fj, fk), id);
                        }
                    }
                }
        }
    });
    std::vector<Crossing> crossings;
    std::vector<std::pair<std::size_t, uint32_t>> ends;  // (field voxel, crossing)
    for (const Ends& e : perSlice) {
        const auto first = uint32_t(crossings.size());
        crossings.insert(crossings.end(), e.crossings.begin(), e.crossings.end());
        for (const auto& [voxel, id] : e.sites)
            ends.emplace_back(voxel, first + id);
    }
    perSlice.clear();
    std::sort(ends.begin(), ends.end());
    // Each site (a voxel at an end of some crossing edge) numbered by its first entry in `ends`.
    std::vector<int32_t> site = freshVector<int32_t>(count, -1);
    for (std::size_t e = 0; e < ends.size(); ++e)
        if (e == 0 || ends[e].first != ends[e - 1].first)
            site[ends[e].first] = int32_t(e);

    std::vector<float> mm = freshVector<float>(count);
    if (!crossings.empty())
        nearestSites(dims, sp, mm, site);
    // The distance from each voxel to the surface: to the crossings of its nearest site. The
    // nearest voxel centre is not always the one whose crossing is nearest (a crossing lies up to
    // half an edge from its voxel, and across a slope the centres stand at every height): within
    // two voxels of the surface (the band, where it matters most), each voxel then takes the
    // crossings its face neighbours found where they lie nearer, four times over, what one voxel
    // gained spreading to the next. Farther out, also the one its nearest site found so, and
    // within four voxels those the site's face neighbours found: from afar the surface is seen at
    // a narrow angle and the crossings of the nearest site stand for it.
    const float radius = float(0.5 * std::max({sp.x, sp.y, sp.z}));
    const float near2 = float(4 * std::max({sp.x * sp.x, sp.y * sp.y, sp.z * sp.z}));
    std::vector<int32_t> nearest = freshVector<int32_t>(count, -1);  // a crossing per voxel
    auto distanceTo = [&](int32_t c, std::size_t t) {
        const int i = int(t % nx), j = int(t / nx % std::size_t(dims[1])), k = int(t / plane);
        return patchDistance(crossings[std::size_t(c)], float(i * sp.x), float(j * sp.y),
                             float(k * sp.z), radius);
    };
    auto siteCrossings = [&](std::size_t t, float& best, int32_t& which) {
        const std::size_t first = std::size_t(site[t]), b = ends[first].first;
        for (std::size_t e = first; e < ends.size() && ends[e].first == b; ++e)
            if (const float d = distanceTo(int32_t(ends[e].second), t); d < best) {
                best = d;
                which = int32_t(ends[e].second);
            }
    };
    std::vector<std::vector<std::size_t>> bandSlices(static_cast<std::size_t>(dims[2]));
    parallelFor(dims[2], count, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (std::size_t t = std::size_t(k) * plane; t < std::size_t(k + 1) * plane; ++t) {
                if (site[t] < 0 || mm[t] > near2)
                    continue;
                float best = kFar;
                int32_t which = -1;
                siteCrossings(t, best, which);
                nearest[t] = which;
                bandSlices[std::size_t(k)].push_back(t);
            }
    });
    std::vector<std::size_t> band;
    for (const auto& b : bandSlices)
        band.insert(band.end(), b.begin(), b.end());
    bandSlices.clear();
    std::vector<int32_t> next(band.size());
    const std::ptrdiff_t steps[6] = {-1,
                                     1,
                                     -std::ptrdiff_t(nx),
                                     std::ptrdiff_t(nx),
                                     -std::ptrdiff_t(plane),
                                     std::ptrdiff_t(plane)};
    for (int round = 0; round < 4; ++round) {
        // Every voxel from its neighbours' choices of the round before: the same whatever the
        // threads.
        parallelFor(int(band.size()), band.size() * 8, [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                const std::size_t t = band[std::size_t(b)];
                const int at[3] = {int(t % nx), int(t / nx % std::size_t(dims[1])), int(t / plane)};
                int32_t which = nearest[t];
                float best = which >= 0 ? distanceTo(which, t) : kFar;
                for (int s6 = 0; s6 < 6; ++s6) {
                    const int a = s6 / 2, q = at[a] + ((s6 & 1) ? 1 : -1);
                    if (q < 0 || q >= dims[a])
                        continue;
                    const int32_t c = nearest[std::size_t(std::ptrdiff_t(t) + steps[s6])];
                    if (c < 0 || c == which)
                        continue;
                    if (const float d = distanceTo(c, t); d < best) {
                        best = d;
                        which = c;
                    }
                }
                next[std::size_t(b)] = which;
            }
        });
        for (std::size_t b = 0; b < band.size(); ++b)
            nearest[band[b]] = next[b];
    }
    const float around2 = 4 * near2;  // four voxels
    parallelFor(dims[2], count * 2, [&](int k0, int k1) {
        for (std::size_t t = std::size_t(k0) * plane; t < std::size_t(k1) * plane; ++t) {
            float best = kFar;
            if (nearest[t] >= 0) {  // in the band: its own choice
                best = distanceTo(nearest[t], t);
            } else if (site[t] >= 0) {
                int32_t which = -1;
                siteCrossings(t, best, which);
                const std::size_t b = ends[std::size_t(site[t])].first;
                if (nearest[b] >= 0)
                    best = std::min(best, distanceTo(nearest[b], t));
                if (mm[t] <= around2) {
                    const int at[3] = {int(b % nx), int(b / nx % std::size_t(dims[1])),
                                       int(b / plane)};
                    for (int s6 = 0; s6 < 6; ++s6) {
                        const int a = s6 / 2, q = at[a] + ((s6 & 1) ? 1 : -1);
                        if (q < 0 || q >= dims[a])
                            continue;
                        const int32_t c = nearest[std::size_t(std::ptrdiff_t(b) + steps[s6])];
                        if (c >= 0)
                            best = std::min(best, distanceTo(c, t));
                    }
                }
            }
            mm[t] = inside[t] ? -best : best;
        }
    });
    out.mm = std::move(mm);
    return out;
}

void squaredDistance(const std::vector<uint8_t>& sites, uint8_t siteValue,
                     const std::array<int, 3>& dims, const Vec3& spacing, std::vector<float>& f) {
    std::vector<int32_t> site = freshVector<int32_t>(sites.size());
    parallelFor(dims[2], sites.size(), [&](int k0, int k1) {
        const std::size_t plane = std::size_t(dims[0]) * std::size_t(dims[1]);
        for (std::size_t i = std::size_t(k0) * plane; i < std::size_t(k1) * plane; ++i)
            site[i] = sites[i] == siteValue ? 0 : -1;
    });
    f.resize(sites.size());
    nearestSites(dims, spacing, f, site);
}

}  // namespace clearview::seg
