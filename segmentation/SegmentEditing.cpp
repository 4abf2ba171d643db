#include "segmentation/SegmentEditing.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"
#include "core/Text.h"
#include "segmentation/DistanceTransform.h"

namespace clearview::seg {

namespace {

// Bits [s, e) of a row set (or cleared).
void setBits(uint64_t* row, int s, int e) {
    if (s >= e)
        return;
    const int w0 = s >> 6, w1 = (e - 1) >> 6;
    const uint64_t first = ~uint64_t(0) << (s & 63);
    const uint64_t last = ~uint64_t(0) >> (63 - ((e - 1) & 63));
    if (w0 == w1) {
        row[w0] |= first & last;
        return;
    }
    row[w0] |= first;
    for (int w = w0 + 1; w < w1; ++w)
        row[w] = ~uint64_t(0);
    row[w1] |= last;
}

// f(begin, end) for each run of set bits of a row, in order. The bits past the row's end are 0,
// so a run ends within the row's words.
template <typename F>
void forRuns(const uint64_t* row, int words, F&& f) {
    int w = 0;
    uint64_t x = row[0];
    while (true) {
        while (x == 0) {
            if (++w == words)
                return;
            x = row[w];
        }
        const int s = w * 64 + std::countr_zero(x);
        uint64_t y = ~row[w] & (~uint64_t(0) << (s & 63));
        while (y == 0) {
            if (++w == words) {
                f(s, words * 64);
                return;
            }
            y = ~row[w];
        }
        const int e = w * 64 + std::countr_zero(y);
        f(s, e);
        x = row[w] & (~uint64_t(0) << (e & 63));
    }
}

// ---- Threshold of one row of values into bits.

struct IntRange {
    int lo = 1, hi = 0;  // empty when lo > hi
};
IntRange intRange(ValueRange r) {
    // Voxels are whole numbers: LO..HI holds those from ceil(LO) to floor(HI).
    const double lo = std::max(std::ceil(r.lo), double(kVoxelMin));
    const double hi = std::min(std::floor(r.hi), double(kVoxelMax));
    if (!(lo <= hi))
        return {};
    return {int(lo), int(hi)};
}

void thresholdRow(const int16_t* v, int n, IntRange r, uint64_t* out) {
    const int words = (n + 63) / 64;
    int i = 0;
#if defined(__SSE2__)
    const __m128i lo = _mm_set1_epi16(int16_t(r.lo)), hi = _mm_set1_epi16(int16_t(r.hi));
    auto outside16 = [&](const int16_t* p) {
        const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 8));
        const __m128i oa = _mm_or_si128(_mm_cmplt_epi16(a, lo), _mm_cmpgt_epi16(a, hi));
        const __m128i ob = _mm_or_si128(_mm_cmplt_epi16(b, lo), _mm_cmpgt_epi16(b, hi));
        return uint64_t(uint32_t(_mm_movemask_epi8(_mm_packs_epi16(oa, ob))));
    };
    for (; i + 64 <= n; i += 64) {
        const uint64_t outside = outside16(v + i) | outside16(v + i + 16) << 16 |
                                 outside16(v + i + 32) << 32 | outside16(v + i + 48) << 48;
        out[i >> 6] = ~outside;
    }
#endif
    for (; i < words * 64; i += 64) {
        uint64_t w = 0;
        const int m = std::min(64, n - i);
        for (int b = 0; b < m; ++b)
            w |= uint64_t(v[i + b] >= r.lo && v[i + b] <= r.hi) << b;
        out[i >> 6] = w;
    }
}

// ---- Runs and connected components.

// Every run of set bits, row by row: the runs of row r are begin/end[rowStart[r] .. rowStart[r+1]).
struct Runs {
    std::vector<std::size_t> rowStart;
    std::vector<int32_t> begin, end;
};

Runs findRuns(const BitMask& m) {
    Runs out;
    const int rows = m.rows(), words = m.wordsPerRow();
    out.rowStart.assign(std::size_t(rows) + 1, 0);
    parallelFor(rows, m.words().size() * 64, [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            const uint64_t* row = m.row(r);
            std::size_t n = 0;
            uint64_t carry = 0;
            for (int w = 0; w < words; ++w) {
                n += std::size_t(std::popcount(row[w] & ~((row[w] << 1) | carry)));
                carry = row[w] >> 63;
            }
            out.rowStart[std::size_t(r) + 1] = n;
        }
    });
    for (int r = 0; r < rows; ++r)
        out.rowStart[std::size_t(r) + 1] += out.rowStart[std::size_t(r)];
    out.begin.resize(out.rowStart.back());
    out.end.resize(out.rowStart.back());
    parallelFor(rows, m.words().size() * 64, [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            std::size_t at = out.rowStart[std::size_t(r)];
            forRuns(m.row(r), words, [&](int s, int e) {
                out.begin[at] = s;
                out.end[at] = e;
                ++at;
            });
        }
    });
    return out;
}

// Connected components of the runs: root[n] is the smallest run index of run n's component.
struct Components {
    Runs runs;
    std::vector<uint32_t> root;
};

Components labelComponents(const BitMask& m, Connectivity c) {
    Components out;
    out.runs = findRuns(m);
    const Runs& runs = out.runs;
    const std::size_t n = runs.begin.size();
    if (n >= std::numeric_limits<uint32_t>::max())
        throw InputError("the segment has more runs of voxels than this program can label");
    std::vector<uint32_t> parent(n);
    for (std::size_t i = 0; i < n; ++i)
        parent[i] = uint32_t(i);
    // Union-find linking the larger root under the smaller, so that a run's parent never has a
    // larger index than the run: roots are then resolved in one pass in index order.
    auto find = [&](uint32_t x) {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    };
    auto unite = [&](uint32_t a, uint32_t b) {
        a = find(a);
        b = find(b);
        if (a < b)
            parent[b] = a;
        else if (b < a)
            parent[a] = b;
    };
    const int nj = m.dims()[1], nk = m.dims()[2];
    const int slack = c == Connectivity::Full ? 1 : 0;  // diagonal neighbours along i
    // The rows before (j, k) in index order that touch it.
    std::vector<std::array<int, 2>> before = {{-1, 0}, {0, -1}};
    if (c == Connectivity::Full)
        before = {{-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
    auto joinRows = [&](int j, int k, int jb, int kb) {
        const std::size_t a0 = runs.rowStart[std::size_t(k) * nj + j],
                          a1 = runs.rowStart[std::size_t(k) * nj + j + 1],
                          b0 = runs.rowStart[std::size_t(kb) * nj + jb],
                          b1 = runs.rowStart[std::size_t(kb) * nj + jb + 1];
        std::size_t a = a0, b = b0;
        while (a < a1 && b < b1) {
            if (runs.begin[b] < runs.end[a] + slack && runs.begin[a] < runs.end[b] + slack)
                unite(uint32_t(a), uint32_t(b));
            if (runs.end[a] < runs.end[b])
                ++a;
            else
                ++b;
        }
    };
    // Slabs of slices on their own threads (their runs' roots stay within the slab), then the
    // planes where two slabs meet, on this thread.
    std::mutex lock;
    std::vector<int> slabStarts;
    parallelFor(nk, m.words().size() * 64, [&](int k0, int k1) {
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < nj; ++j)
                for (const auto& [dj, dk] : before) {
                    const int jb = j + dj, kb = k + dk;
                    if (jb < 0 || jb >= nj || kb < k0)
                        continue;
                    joinRows(j, k, jb, kb);
                }
        const std::lock_guard<std::mutex> hold(lock);
        slabStarts.push_back(k0);
    });
    for (int k : slabStarts) {
        if (k == 0)
            continue;
        for (int j = 0; j < nj; ++j)
            for (const auto& [dj, dk] : before) {
                const int jb = j + dj;
                if (dk == 0 || jb < 0 || jb >= nj)
                    continue;
                joinRows(j, k, jb, k - 1);
            }
    }
    for (std::size_t i = 0; i < n; ++i)
        parent[i] = parent[i] == i ? uint32_t(i) : parent[parent[i]];
    out.root = std::move(parent);
    return out;
}

// The mask of the runs whose root `keep` accepts.
template <typename Keep>
BitMask maskOfComponents(const BitMask& m, const Components& comp, Keep&& keep) {
    BitMask out(m.grid());
    parallelFor(m.rows(), m.words().size() * 64, [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            uint64_t* row = out.row(r);
            for (std::size_t n = comp.runs.rowStart[std::size_t(r)];
                 n < comp.runs.rowStart[std::size_t(r) + 1]; ++n)
                if (keep(comp.root[n]))
                    setBits(row, comp.runs.begin[n], comp.runs.end[n]);
        }
    });
    return out;
}

// Voxels per component, indexed by root run.
std::vector<std::size_t> componentVoxels(const Components& comp) {
    std::vector<std::size_t> voxels(comp.root.size(), 0);
    for (std::size_t n = 0; n < comp.root.size(); ++n)
        voxels[comp.root[n]] += std::size_t(comp.runs.end[n] - comp.runs.begin[n]);
    return voxels;
}

// ---- Distance-based growing and shrinking on the box the result can differ in.

struct Box {
    std::array<int, 3> start, dims;  // start may be -1 and start + dims may be grid dims + 1
    std::size_t count() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
};

// A mask's box grown by r voxels along each axis, within the grid.
Box grownWithin(const IndexBox& bounds, const Grid& g, const std::array<int, 3>& r) {
    Box b;
    for (int a = 0; a < 3; ++a) {
        b.start[a] = std::max(bounds.lo[a] - r[std::size_t(a)], 0);
        b.dims[a] = std::min(bounds.hi[a] + r[std::size_t(a)], g.dims[a] - 1) - b.start[a] + 1;
    }
    return b;
}

// Within each of the box's voxels: 1 where the mask is set (0 for voxels outside the grid).
std::vector<uint8_t> boxSites(const BitMask& m, const Box& b) {
    std::vector<uint8_t> site = freshVector<uint8_t>(b.count(), 0);
    const auto& d = m.dims();
    parallelFor(b.dims[2], b.count(), [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z) {
            const int k = b.start[2] + z;
            if (k < 0 || k >= d[2])
                continue;
            for (int y = 0; y < b.dims[1]; ++y) {
                const int j = b.start[1] + y;
                if (j < 0 || j >= d[1])
                    continue;
                const uint64_t* row = m.row(j, k);
                uint8_t* s = site.data() + (std::size_t(z) * b.dims[1] + y) * b.dims[0];
                for (int x = 0; x < b.dims[0]; ++x) {
                    const int i = b.start[0] + x;
                    if (i >= 0 && i < d[0])
                        s[x] = uint8_t((row[i >> 6] >> (i & 63)) & 1u);
                }
            }
        }
    });
    return site;
}

// The segment's surface lies halfway between its voxels and the others, taken as half the finest
// spacing: a voxel is within `mm` of the surface when its centre is within mm + half of the
// nearest voxel across it.
double halfVoxel(const Grid& g) {
    return 0.5 * std::min({g.spacing.x, g.spacing.y, g.spacing.z});
}

// Squared distances compared in float as the transform makes them: a voxel exactly that far
// counts as within.
float withinSquared(double mm) {
    return float(mm * mm * (1 + 1e-5));
}

BitMask grow(const BitMask& m, double mm) {
    const std::optional<IndexBox> bounds = maskBounds(m);
    if (!bounds)
        return m;
    const Grid& g = m.grid();
    const double reach = mm + halfVoxel(g);
    std::array<int, 3> r{};
    for (int a = 0; a < 3; ++a)
        r[std::size_t(a)] = int(std::floor(reach / g.spacing[a] + 1e-6));
    const Box b = grownWithin(*bounds, g, r);
    const std::vector<uint8_t> site = boxSites(m, b);
    std::vector<float> d2 = freshVector<float>(b.count());
    squaredDistance(site, 1, b.dims, g.spacing, d2);
    const float limit = withinSquared(reach);
    BitMask out = m;
    parallelFor(b.dims[2], b.count(), [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z)
            for (int y = 0; y < b.dims[1]; ++y) {
                uint64_t* row = out.row(b.start[1] + y, b.start[2] + z);
                const float* f = d2.data() + (std::size_t(z) * b.dims[1] + y) * b.dims[0];
                for (int x = 0; x < b.dims[0]; ++x)
                    if (f[x] <= limit) {
                        const int i = b.start[0] + x;
                        row[i >> 6] |= uint64_t(1) << (i & 63);
                    }
            }
    });
    return out;
}

// With `edgeOutside`, the voxels beyond the grid count as outside (the segment shrinks away from
// the volume's edge); otherwise only the grid's own outside voxels do.
BitMask shrink(const BitMask& m, double mm, bool edgeOutside) {
    const std::optional<IndexBox> bounds = maskBounds(m);
    if (!bounds)
        return m;
    const Grid& g = m.grid();
    // The nearest outside voxel to an inside one lies in the box grown by a voxel, whose shell is
    // all outside: clamped into that box, any farther one comes nearer.
    Box b;
    for (int a = 0; a < 3; ++a) {
        b.start[a] = std::max(bounds->lo[a] - 1, edgeOutside ? -1 : 0);
        b.dims[a] =
            std::min(bounds->hi[a] + 1, edgeOutside ? g.dims[a] : g.dims[a] - 1) - b.start[a] + 1;
    }
    const std::vector<uint8_t> site = boxSites(m, b);
    std::vector<float> d2 = freshVector<float>(b.count());
    squaredDistance(site, 0, b.dims, g.spacing, d2);
    const float limit = withinSquared(mm + halfVoxel(g));
    BitMask out(g);
    parallelFor(b.dims[2], b.count(), [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z) {
            const int k = b.start[2] + z;
            if (k < 0 || k >= g.dims[2])
                continue;
            for (int y = 0; y < b.dims[1]; ++y) {
                const int j = b.start[1] + y;
                if (j < 0 || j >= g.dims[1])
                    continue;
                uint64_t* row = out.row(j, k);
                const std::size_t at = (std::size_t(z) * b.dims[1] + y) * b.dims[0];
                for (int x = 0; x < b.dims[0]; ++x)
                    if (site[at + x] && d2[at + x] > limit) {
                        const int i = b.start[0] + x;
                        row[i >> 6] |= uint64_t(1) << (i & 63);
                    }
            }
        }
    });
    return out;
}

void checkMm(double mm, const char* what) {
    if (!std::isfinite(mm) || std::abs(mm) > 1000)
        throw InputError(std::string(what) + " of " + formatNumber(mm, 4) +
                         " mm: expected at most 1000 mm");
}

// ---- Geometry of grid rows: voxel centres of row (j, k) are origin + i * step (LPS mm).

struct RowLine {
    Vec3 origin, step;
};
RowLine rowLine(const Grid& g, int j, int k) {
    return {g.indexToLps({0, double(j), double(k)}), g.indexToLpsMatrix().column(0)};
}

// Voxel indices i (inclusive range) with a i^2 + b i + c <= 0; empty (lo > hi) when none.
std::array<double, 2> quadraticBelowZero(double a, double b, double c) {
    if (a <= 1e-12) {
        if (std::abs(b) <= 1e-12)
            return c <= 0 ? std::array<double, 2>{-1e30, 1e30} : std::array<double, 2>{1, 0};
        const double r = -c / b;
        return b > 0 ? std::array<double, 2>{-1e30, r} : std::array<double, 2>{r, 1e30};
    }
    const double disc = b * b - 4 * a * c;
    if (disc < 0)
        return {1, 0};
    const double s = std::sqrt(disc);
    return {(-b - s) / (2 * a), (-b + s) / (2 * a)};
}

// For every row a brush touches, the voxel span it covers: f(j, k, i0, i1) with i0 <= i1 inside
// the row.
template <typename F>
void forBrushSpans(const Grid& g, const Brush& brush, F&& f) {
    const double r = brush.radiusMm;
    if (!(r > 0) || !std::isfinite(r) || r > 1000)
        throw InputError("a brush of radius " + formatNumber(r, 4) +
                         " mm: expected more than 0 and at most 1000 mm");
    const Mat3 toIndex = inverse(g.indexToLpsMatrix());
    const Vec3 c = g.lpsToIndex(brush.centerLps);
    std::array<int, 2> range[3];
    for (int a = 0; a < 3; ++a) {
        const double extent = r * length(toIndex.row(a)) + 1;
        range[a] = {std::max(0, int(std::floor(c[a] - extent))),
                    std::min(g.dims[a] - 1, int(std::ceil(c[a] + extent)))};
    }
    std::optional<Vec3> n;
    double halfThickness = 0;
    if (brush.discNormal) {
        n = normalize(*brush.discNormal);
        if (length(*n) < 0.5)
            throw InputError("a disc brush needs a normal that is not zero");
        const Mat3 m = g.indexToLpsMatrix();
        for (int a = 0; a < 3; ++a)
            halfThickness += 0.5 * std::abs(dot(*n, m.column(a)));  // half a voxel's extent
    }
    for (int k = range[2][0]; k <= range[2][1]; ++k)
        for (int j = range[1][0]; j <= range[1][1]; ++j) {
            const RowLine line = rowLine(g, j, k);
            const Vec3 w0 = line.origin - brush.centerLps, u = line.step;
            std::array<double, 2> span;
            if (!n) {
                span = quadraticBelowZero(dot(u, u), 2 * dot(u, w0), dot(w0, w0) - r * r);
            } else {
                const Vec3 u1 = u - *n * dot(u, *n), w1 = w0 - *n * dot(w0, *n);
                span = quadraticBelowZero(dot(u1, u1), 2 * dot(u1, w1), dot(w1, w1) - r * r);
                // |dot(w0 + i u, n)| <= halfThickness
                const double a = dot(w0, *n), b = dot(u, *n);
                if (std::abs(b) < 1e-12) {
                    if (std::abs(a) > halfThickness)
                        continue;
                } else {
                    double t0 = (-halfThickness - a) / b, t1 = (halfThickness - a) / b;
                    if (t0 > t1)
                        std::swap(t0, t1);
                    span = {std::max(span[0], t0), std::min(span[1], t1)};
                }
            }
            const double lo = std::max(std::ceil(span[0] - 1e-9), 0.0);
            const double hi = std::min(std::floor(span[1] + 1e-9), double(g.dims[0] - 1));
            if (lo <= hi)
                f(j, k, int(lo), int(hi));
        }
}

// The editable bits of row r (all ones within the row when everywhere is editable).
void editableRow(const EditMask& e, const BitMask& shape, int r, uint64_t* out) {
    const int words = shape.wordsPerRow();
    if (e.values) {
        const Volume& v = *e.volume;
        thresholdRow(v.voxels.data() + std::size_t(r) * std::size_t(shape.dims()[0]),
                     shape.dims()[0], intRange(*e.values), out);
    } else {
        for (int w = 0; w < words; ++w)
            out[w] = ~uint64_t(0);
        out[words - 1] = shape.lastWordBits();
    }
    if (e.inside) {
        const uint64_t* in = e.inside->row(r);
        for (int w = 0; w < words; ++w)
            out[w] &= in[w];
    }
}

void checkEditMask(const EditMask& e, const BitMask& target) {
    if (e.inside && e.inside->dims() != target.dims())
        throw InputError("the segment that masks the edit lies on another grid");
    if (e.values && (!e.volume || e.volume->grid.dims != target.dims()))
        throw InputError("masking by value needs the segment's own volume");
}

}  // namespace

// ---- Threshold

BitMask threshold(const Volume& volume, ValueRange range) {
    BitMask out(volume.grid);
    thresholdInto(volume, range, out);
    return out;
}

void thresholdInto(const Volume& volume, ValueRange range, BitMask& out) {
    if (out.dims() != volume.grid.dims)
        out = BitMask(volume.grid);
    if (volume.voxels.size() != volume.grid.voxelCount())
        throw InputError("the volume holds no voxels to threshold");
    const IntRange r = intRange(range);
    const int nx = volume.grid.dims[0];
    parallelFor(out.rows(), volume.voxels.size(), [&](int r0, int r1) {
        for (int row = r0; row < r1; ++row) {
            uint64_t* bits = out.row(row);
            if (r.lo > r.hi) {
                std::fill(bits, bits + out.wordsPerRow(), 0);
                continue;
            }
            thresholdRow(volume.voxels.data() + std::size_t(row) * std::size_t(nx), nx, r, bits);
        }
    });
}

// ---- Seeds and islands

std::optional<std::array<int, 3>> voxelAt(const Grid& g, Vec3 lps) {
    const Vec3 p = g.lpsToIndex(lps);
    std::array<int, 3> v{};
    for (int a = 0; a < 3; ++a) {
        if (!(p[a] >= -0.5 && p[a] < g.dims[a] - 0.5))
            return std::nullopt;
        v[std::size_t(a)] = std::clamp(int(std::lround(p[a])), 0, g.dims[a] - 1);
    }
    return v;
}

BitMask keepConnected(const BitMask& m, const std::array<int, 3>& seed, Connectivity c) {
    return keepConnected(m, std::vector<std::array<int, 3>>{seed}, c);
}

BitMask keepConnected(const BitMask& m, const std::vector<std::array<int, 3>>& seeds,
                      Connectivity c) {
    for (const auto& seed : seeds)
        if (!m.contains(seed) || !m.get(seed[0], seed[1], seed[2]))
            throw InputError("the seed voxel (" + std::to_string(seed[0]) + ", " +
                             std::to_string(seed[1]) + ", " + std::to_string(seed[2]) +
                             ") is not part of the segment");
    const Components comp = labelComponents(m, c);
    std::vector<uint32_t> roots;
    for (const auto& seed : seeds) {
        const std::size_t r =
            std::size_t(seed[1]) + std::size_t(seed[2]) * std::size_t(m.dims()[1]);
        for (std::size_t n = comp.runs.rowStart[r]; n < comp.runs.rowStart[r + 1]; ++n)
            if (comp.runs.begin[n] <= seed[0] && seed[0] < comp.runs.end[n])
                roots.push_back(comp.root[n]);
    }
    return maskOfComponents(m, comp, [&roots](uint32_t x) {
        return std::find(roots.begin(), roots.end(), x) != roots.end();
    });
}

BitMask keepLargestIsland(const BitMask& m, Connectivity c) {
    const Components comp = labelComponents(m, c);
    if (comp.root.empty())
        return BitMask(m.grid());
    const std::vector<std::size_t> voxels = componentVoxels(comp);
    const uint32_t best = uint32_t(std::max_element(voxels.begin(), voxels.end()) - voxels.begin());
    return maskOfComponents(m, comp, [best](uint32_t x) { return x == best; });
}

BitMask removeSmallIslands(const BitMask& m, double minMl, Connectivity c) {
    if (!(minMl >= 0) || !std::isfinite(minMl))
        throw InputError("islands of less than " + formatNumber(minMl, 4) +
                         " mL: expected a volume of 0 mL or more");
    const Components comp = labelComponents(m, c);
    const std::vector<std::size_t> voxels = componentVoxels(comp);
    const double ml = voxelMl(m.grid());
    return maskOfComponents(
        m, comp, [&](uint32_t x) { return double(voxels[x]) * ml >= minMl * (1 - 1e-9); });
}

std::vector<Island> islands(const BitMask& m, Connectivity c) {
    const Components comp = labelComponents(m, c);
    const std::vector<std::size_t> voxels = componentVoxels(comp);
    const double ml = voxelMl(m.grid());
    std::vector<Island> out;
    const int nj = m.dims()[1];
    for (int r = 0; r < m.rows(); ++r)
        for (std::size_t n = comp.runs.rowStart[std::size_t(r)];
             n < comp.runs.rowStart[std::size_t(r) + 1]; ++n)
            if (comp.root[n] == n)
                out.push_back(
                    {voxels[n], double(voxels[n]) * ml, {comp.runs.begin[n], r % nj, r / nj}});
    std::stable_sort(out.begin(), out.end(),
                     [](const Island& a, const Island& b) { return a.voxels > b.voxels; });
    return out;
}

// ---- Margin, hollow, holes, smoothing

BitMask margin(const BitMask& m, double mm) {
    checkMm(mm, "a margin");
    if (mm == 0)
        return m;
    return mm > 0 ? grow(m, mm) : shrink(m, -mm, true);
}

BitMask hollow(const BitMask& m, double thicknessMm, ShellSide side) {
    checkMm(thicknessMm, "a shell");
    if (!(thicknessMm > 0))
        throw InputError("a shell of " + formatNumber(thicknessMm, 4) +
                         " mm: expected more than 0 mm");
    BitMask outer = side == ShellSide::Inside    ? m
                    : side == ShellSide::Outside ? grow(m, thicknessMm)
                                                 : grow(m, thicknessMm / 2);
    const BitMask inner = side == ShellSide::Inside    ? shrink(m, thicknessMm, true)
                          : side == ShellSide::Outside ? m
                                                       : shrink(m, thicknessMm / 2, true);
    subtract(outer, inner);
    return outer;
}

BitMask fillHoles(const BitMask& m) {
    BitMask background = m;
    invert(background);
    const Components comp = labelComponents(background, Connectivity::Faces);
    const auto& d = m.dims();
    std::vector<bool> reachesEdge(comp.root.size(), false);
    for (int r = 0; r < background.rows(); ++r) {
        const int j = r % d[1], k = r / d[1];
        const bool edgeRow = j == 0 || k == 0 || j == d[1] - 1 || k == d[2] - 1;
        for (std::size_t n = comp.runs.rowStart[std::size_t(r)];
             n < comp.runs.rowStart[std::size_t(r) + 1]; ++n)
            if (edgeRow || comp.runs.begin[n] == 0 || comp.runs.end[n] == d[0])
                reachesEdge[comp.root[n]] = true;
    }
    BitMask holes = maskOfComponents(background, comp, [&](uint32_t x) { return !reachesEdge[x]; });
    unite(holes, m);
    return holes;
}

namespace {

// Majority in a box of (2h+1) voxels per axis: separable running sums on the mask's box grown by
// h, counts as 32-bit integers.
BitMask median(const BitMask& m, const std::array<int, 3>& h) {
    const std::optional<IndexBox> bounds = maskBounds(m);
    if (!bounds)
        return m;
    const Grid& g = m.grid();
    const Box b = grownWithin(*bounds, g, h);
    // Counts along i first, from the whole rows (voxels left of the box count too).
    std::vector<uint32_t> count = freshVector<uint32_t>(b.count());
    parallelFor(b.dims[2], b.count(), [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z)
            for (int y = 0; y < b.dims[1]; ++y) {
                const uint64_t* row = m.row(b.start[1] + y, b.start[2] + z);
                auto bit = [&](int i) {
                    return i >= 0 && i < g.dims[0] ? uint32_t((row[i >> 6] >> (i & 63)) & 1u) : 0u;
                };
                uint32_t* out = count.data() + (std::size_t(z) * b.dims[1] + y) * b.dims[0];
                uint32_t s = 0;
                for (int i = b.start[0] - h[0]; i <= b.start[0] + h[0]; ++i)
                    s += bit(i);
                for (int x = 0; x < b.dims[0]; ++x) {
                    out[x] = s;
                    const int i = b.start[0] + x;
                    s += bit(i + h[0] + 1);
                    s -= bit(i - h[0]);
                }
            }
    });
    // Then along j and k within the box: voxels outside it are 0 there (at least h from the
    // segment, so none of theirs counts).
    auto along = [&](int axis) {
        const int n = b.dims[axis], hh = h[axis];
        if (hh == 0)
            return;
        const std::size_t stride =
            axis == 1 ? std::size_t(b.dims[0]) : std::size_t(b.dims[0]) * b.dims[1];
        const int outer = axis == 1 ? b.dims[2] : b.dims[1];
        parallelFor(outer, b.count(), [&](int o0, int o1) {
            std::vector<uint32_t> line(static_cast<std::size_t>(n));
            for (int o = o0; o < o1; ++o)
                for (int x = 0; x < b.dims[0]; ++x) {
                    const std::size_t base = (axis == 1 ? std::size_t(o) * b.dims[1] * b.dims[0]
                                                        : std::size_t(o) * b.dims[0]) +
                                             std::size_t(x);
                    for (int q = 0; q < n; ++q)
                        line[std::size_t(q)] = count[base + std::size_t(q) * stride];
                    uint32_t s = 0;
                    for (int q = 0; q <= std::min(hh, n - 1); ++q)
                        s += line[std::size_t(q)];
                    for (int q = 0; q < n; ++q) {
                        count[base + std::size_t(q) * stride] = s;
                        if (q + hh + 1 < n)
                            s += line[std::size_t(q + hh + 1)];
                        if (q - hh >= 0)
                            s -= line[std::size_t(q - hh)];
                    }
                }
        });
    };
    along(1);
    along(2);
    const uint64_t full = uint64_t(2 * h[0] + 1) * uint64_t(2 * h[1] + 1) * uint64_t(2 * h[2] + 1);
    BitMask out(g);
    parallelFor(b.dims[2], b.count(), [&](int z0, int z1) {
        for (int z = z0; z < z1; ++z)
            for (int y = 0; y < b.dims[1]; ++y) {
                uint64_t* row = out.row(b.start[1] + y, b.start[2] + z);
                const uint32_t* c = count.data() + (std::size_t(z) * b.dims[1] + y) * b.dims[0];
                for (int x = 0; x < b.dims[0]; ++x)
                    if (2 * uint64_t(c[x]) > full) {
                        const int i = b.start[0] + x;
                        row[i >> 6] |= uint64_t(1) << (i & 63);
                    }
            }
    });
    return out;
}

}  // namespace

BitMask smooth(const BitMask& m, Smoothing kind, double mm) {
    checkMm(mm, "smoothing");
    if (!(mm > 0))
        throw InputError("smoothing by " + formatNumber(mm, 4) + " mm: expected more than 0 mm");
    switch (kind) {
        case Smoothing::Median: {
            std::array<int, 3> h{};
            for (int a = 0; a < 3; ++a)
                h[std::size_t(a)] = int(std::lround(mm / m.grid().spacing[a]));
            if (h == std::array<int, 3>{0, 0, 0})
                return m;
            return median(m, h);
        }
        case Smoothing::Opening:
            return grow(shrink(m, mm, false), mm);
        case Smoothing::Closing:
            return shrink(grow(m, mm), mm, false);
    }
    return m;
}

// ---- Scissors

BitMask scissorsRegion(const Grid& g, const ScissorsShape& shape) {
    const std::vector<Vec3>& poly = shape.polygonLps;
    if (poly.size() < 3)
        throw InputError("scissors need a polygon of at least 3 points");
    // The polygon's plane by Newell's method.
    Vec3 normal{};
    for (std::size_t v = 0; v < poly.size(); ++v) {
        const Vec3 a = poly[v], b = poly[(v + 1) % poly.size()];
        normal = normal + cross(a, b);
    }
    double extent = 0;
    for (const Vec3& p : poly)
        extent = std::max(extent, length(p - poly[0]));
    if (!(length(normal) > 1e-9 * extent * extent) || !(extent > 0))
        throw InputError("the scissors' polygon has no area (its points lie on a line)");
    normal = normalize(normal);
    const bool central = shape.eye.has_value();
    const Vec3 eye = central ? *shape.eye : Vec3{};
    const Vec3 dir = normalize(shape.direction);
    if (!central && !(std::abs(dot(dir, normal)) > 1e-9))
        throw InputError("the scissors' direction lies in the polygon's plane");
    // Which side of the eye the polygon lies on: voxels there are in front.
    const double frontSign = central ? (dot(normal, poly[0] - eye) >= 0 ? 1.0 : -1.0) : 1.0;
    if (central && std::abs(dot(normal, poly[0] - eye)) < 1e-12)
        throw InputError("the scissors' polygon plane passes through the eye");
    // Each edge's wedge: the plane through the edge and the projection direction (or the eye).
    struct Edge {
        Vec3 a, b, n;
    };
    std::vector<Edge> edges;
    for (std::size_t v = 0; v < poly.size(); ++v) {
        const Vec3 a = poly[v], b = poly[(v + 1) % poly.size()];
        edges.push_back({a, b, central ? cross(a - eye, b - eye) : cross(b - a, dir)});
    }
    BitMask out(g);
    const int nx = g.dims[0], nj = g.dims[1];
    // The projection of a single point: inside by the even-odd rule in the polygon's plane.
    auto pointInside = [&](Vec3 p) {
        Vec3 q;
        if (central) {
            const double t = dot(normal, poly[0] - eye) / dot(normal, p - eye);
            if (!(t > 0))
                return false;
            q = eye + (p - eye) * t;
        } else {
            q = p + dir * (dot(normal, poly[0] - p) / dot(normal, dir));
        }
        // A ray in the plane from q along u, counting the edges it crosses.
        const Vec3 u = normalize(poly[1] - poly[0]), w = cross(normal, u);
        bool inside = false;
        for (const Edge& e : edges) {
            const double ya = dot(e.a - q, w), yb = dot(e.b - q, w);
            if ((ya > 0) == (yb > 0))
                continue;
            const double xa = dot(e.a - q, u), xb = dot(e.b - q, u);
            if (xa + (xb - xa) * ya / (ya - yb) > 0)
                inside = !inside;
        }
        return inside;
    };
    parallelFor(out.rows(), g.voxelCount(), [&](int r0, int r1) {
        std::vector<double> crossings;
        for (int r = r0; r < r1; ++r) {
            const int j = r % nj, k = r / nj;
            const RowLine line = rowLine(g, j, k);
            const Vec3 o = line.origin, u = line.step;
            // Voxels in front of the eye: front0 + i front1 > 0.
            double iLo = -0.5, iHi = nx - 0.5;  // the row, as a range of i
            const double front0 = central ? frontSign * dot(normal, o - eye) : 1;
            const double front1 = central ? frontSign * dot(normal, u) : 0;
            if (central) {
                if (std::abs(front1) < 1e-12) {
                    if (front0 <= 0)
                        continue;
                } else if (front1 > 0) {
                    iLo = std::max(iLo, -front0 / front1);
                } else {
                    iHi = std::min(iHi, -front0 / front1);
                }
                if (iLo >= iHi)
                    continue;
            }
            // The plane through the row and the projection: its trace on the polygon's plane
            // is the line the row's voxels project onto.
            const Vec3 nRow = central ? cross(u, o - eye) : cross(u, dir);
            uint64_t* bits = out.row(r);
            if (length(nRow) < 1e-9 * length(u) * std::max(1.0, central ? length(o - eye) : 1.0)) {
                // The row runs along the projection: its voxels project onto one point.
                for (int i = std::max(0, int(std::ceil(iLo))); i < nx && i <= iHi; ++i)
                    if (pointInside(o + u * double(i)))
                        bits[i >> 6] |= uint64_t(1) << (i & 63);
                continue;
            }
            const Vec3 apex = central ? eye : o;
            crossings.clear();
            for (const Edge& e : edges) {
                const double sa = dot(nRow, e.a - apex), sb = dot(nRow, e.b - apex);
                if ((sa > 0) == (sb > 0))
                    continue;
                const double du = dot(e.n, u);
                if (std::abs(du) < 1e-15)
                    continue;  // meets the row at infinity
                const double i = dot(e.n, (central ? eye : e.a) - o) / du;
                if (central) {
                    // Only a crossing in front of the eye counts: the edge point and the row
                    // point on the same ray from the eye.
                    const Vec3 c = e.a + (e.b - e.a) * (sa / (sa - sb));
                    if (dot(o + u * i - eye, c - eye) <= 0)
                        continue;
                }
                crossings.push_back(i);
            }
            std::sort(crossings.begin(), crossings.end());
            // The state at the front interval's low end: outside, but where the row runs towards
            // the eye's horizon (front1 < 0) the low end is the vanishing point's side: the
            // parity of all crossings.
            bool inside = central && front1 < 0 ? (crossings.size() % 2 == 1) : false;
            double from = iLo;
            for (std::size_t c = 0; c <= crossings.size(); ++c) {
                const double to = c < crossings.size() ? std::min(crossings[c], iHi) : iHi;
                if (inside && to > from) {
                    const int s = std::max(0, int(std::floor(from)) + 1);
                    const int e = std::min(nx, int(std::ceil(to)));
                    setBits(bits, s, e);
                }
                if (c < crossings.size() && crossings[c] > iLo)
                    from = std::max(from, crossings[c]);
                inside = !inside;
                if (from >= iHi)
                    break;
            }
        }
    });
    return out;
}

// ---- Brushes

BitMask brushRegion(const Grid& g, const Brush& brush) {
    BitMask out(g);
    forBrushSpans(g, brush,
                  [&](int j, int k, int i0, int i1) { setBits(out.row(j, k), i0, i1 + 1); });
    return out;
}

void paintBrush(BitMask& target, const Brush& brush, bool eraseIt, const EditMask& e) {
    checkEditMask(e, target);
    std::vector<uint64_t> ok(std::size_t(target.wordsPerRow())), span(ok.size());
    forBrushSpans(target.grid(), brush, [&](int j, int k, int i0, int i1) {
        std::fill(span.begin(), span.end(), 0);
        setBits(span.data(), i0, i1 + 1);
        if (!e.everywhere()) {
            editableRow(e, target, j + k * target.dims()[1], ok.data());
            for (std::size_t w = 0; w < span.size(); ++w)
                span[w] &= ok[w];
        }
        uint64_t* row = target.row(j, k);
        for (std::size_t w = 0; w < span.size(); ++w)
            row[w] = eraseIt ? (row[w] & ~span[w]) : (row[w] | span[w]);
    });
}

// ---- Masking

void restrictToEditable(BitMask& region, const EditMask& e) {
    checkEditMask(e, region);
    if (e.everywhere())
        return;
    parallelFor(region.rows(), region.words().size() * 64, [&](int r0, int r1) {
        std::vector<uint64_t> ok(std::size_t(region.wordsPerRow()));
        for (int r = r0; r < r1; ++r) {
            uint64_t* row = region.row(r);
            bool any = false;
            for (int w = 0; w < region.wordsPerRow() && !any; ++w)
                any = row[w] != 0;
            if (!any)
                continue;
            editableRow(e, region, r, ok.data());
            for (int w = 0; w < region.wordsPerRow(); ++w)
                row[w] &= ok[std::size_t(w)];
        }
    });
}

void applyEdit(BitMask& target, const BitMask& result, const EditMask& e) {
    checkEditMask(e, target);
    if (result.dims() != target.dims())
        throw InputError("the edit's result lies on another grid than the segment");
    if (e.everywhere()) {
        target.words() = result.words();
        return;
    }
    parallelFor(target.rows(), target.words().size() * 64, [&](int r0, int r1) {
        std::vector<uint64_t> ok(std::size_t(target.wordsPerRow()));
        for (int r = r0; r < r1; ++r) {
            uint64_t* t = target.row(r);
            const uint64_t* s = result.row(r);
            bool differs = false;
            for (int w = 0; w < target.wordsPerRow() && !differs; ++w)
                differs = t[w] != s[w];
            if (!differs)
                continue;
            editableRow(e, target, r, ok.data());
            for (int w = 0; w < target.wordsPerRow(); ++w)
                t[w] = (t[w] & ~ok[std::size_t(w)]) | (s[w] & ok[std::size_t(w)]);
        }
    });
}

void paint(BitMask& target, const BitMask& region, const EditMask& e) {
    BitMask r = region;
    restrictToEditable(r, e);
    unite(target, r);
}

void erase(BitMask& target, const BitMask& region, const EditMask& e) {
    BitMask r = region;
    restrictToEditable(r, e);
    subtract(target, r);
}

}  // namespace clearview::seg
