#include "segmentation/BodyMask.h"
#include "core/Parallel.h"
#include "core/Volume.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <thread>

namespace clearview::seg {

namespace {

// fn(item, worker) for item 0..count-1 on up to `threads` threads (worker 0..threads-1, for the
// scratch memory of each), through the one parallel-for (core/Parallel.h).
template <typename Fn>
void forEachItem(int count, int threads, Fn&& fn) {
    parallelRanges(count, threads, [&fn](int begin, int end, int worker) {
        for (int n = begin; n < end; ++n)
            fn(n, worker);
    });
}

int threadCount(const BodyMaskOptions& o) {
    return o.threads > 0 ? o.threads : workerThreads();
}

// The grid axis whose direction is closest to the patient's head-feet (LPS z) axis.
int sliceAxisOf(const Grid& g) {
    int best = 2;
    for (int a = 0; a < 3; ++a)
        if (std::abs(g.direction.column(a).z) > std::abs(g.direction.column(best).z) + 1e-9)
            best = a;
    return best;
}

// The voxels of one slice across `axis`: pixel (p, q) of slice t is voxel t * st + p * su + q * sv.
struct SliceLayout {
    int axis = 2, nu = 0, nv = 0, slices = 0;
    std::size_t su = 1, sv = 1, st = 1;
    double spacingU = 1, spacingV = 1;

    SliceLayout(const Grid& g, int sliceAxis) : axis(sliceAxis) {
        const int u = sliceAxis == 0 ? 1 : 0, v = sliceAxis == 2 ? 1 : 2;
        const std::size_t stride[3] = {1, std::size_t(g.dims[0]),
                                       std::size_t(g.dims[0]) * std::size_t(g.dims[1])};
        nu = g.dims[u];
        nv = g.dims[v];
        slices = g.dims[axis];
        su = stride[u];
        sv = stride[v];
        st = stride[axis];
        spacingU = g.spacing[u];
        spacingV = g.spacing[v];
    }
    std::size_t pixels() const { return std::size_t(nu) * std::size_t(nv); }
    std::size_t index(int t, int p, int q) const {
        return std::size_t(t) * st + std::size_t(p) * su + std::size_t(q) * sv;
    }
    bool contiguous() const { return su == 1 && sv == std::size_t(nu); }
    // out[p + q * nu] = f(voxel (p, q) of slice t)
    template <typename T, typename U, typename F>
    void gather(int t, const T* volume, U* __restrict out, F&& f) const {
        if (contiguous()) {
            const T* __restrict in = volume + std::size_t(t) * st;
            const std::size_t n = pixels();
            for (std::size_t px = 0; px < n; ++px)
                out[px] = f(in[px]);
            return;
        }
        for (int q = 0; q < nv; ++q)
            for (int p = 0; p < nu; ++p)
                *out++ = f(volume[index(t, p, q)]);
    }
    void scatter(int t, const std::uint8_t* in, std::uint8_t* volume) const {
        if (contiguous()) {
            std::memcpy(volume + std::size_t(t) * st, in, pixels());
            return;
        }
        for (int q = 0; q < nv; ++q)
            for (int p = 0; p < nu; ++p)
                volume[index(t, p, q)] = *in++;
    }
};

// Vertical distances, in pixels, to the nearest source pixel of the same column (src[px] ==
// source), kFar where the column has none; images of nu x nv, rows of nu. Row by row, so that
// each row's loop vectorises (16-bit: SSE2 has a 16-bit minimum, no 32-bit one).
constexpr std::int16_t kFar = 32000;  // grids are under 32000 voxels a side
void columnDistance(const std::uint8_t* src, std::uint8_t source, int nu, int nv, std::int16_t* c) {
    const std::size_t n = std::size_t(nu);
    for (std::size_t p = 0; p < n; ++p)
        c[p] = src[p] == source ? 0 : kFar;
    for (int q = 1; q < nv; ++q) {
        std::int16_t* __restrict here = c + std::size_t(q) * n;
        const std::int16_t* __restrict before = here - n;
        const std::uint8_t* __restrict in = src + std::size_t(q) * n;
        for (std::size_t p = 0; p < n; ++p) {
            std::int16_t v = std::int16_t(before[p] + 1);
            v = v > kFar ? kFar : v;
            here[p] = in[p] == source ? std::int16_t(0) : v;
        }
    }
    for (int q = nv - 1; q-- > 0;) {
        std::int16_t* __restrict here = c + std::size_t(q) * n;
        const std::int16_t* __restrict after = here + n;
        for (std::size_t p = 0; p < n; ++p) {
            const std::int16_t v = std::int16_t(after[p] + 1);
            here[p] = here[p] < v ? here[p] : v;
        }
    }
}

// A disc of radius r (mm) on pixels of su x sv mm, as the largest vertical pixel offset at each
// horizontal offset d = 0 .. reach: pixel (p + d, q + e) lies in the disc around (p, q) when
// |e| <= limit[|d|].
struct Disc {
    std::vector<std::int16_t> limit;
    Disc(double r, double su, double sv) {
        const int reach = int(std::floor(r / su + 1e-9));
        for (int d = 0; d <= reach; ++d)
            limit.push_back(std::int16_t(
                std::floor(std::sqrt(std::max(0.0, r * r - (d * su) * (d * su))) / sv + 1e-9)));
    }
    int reach() const { return int(limit.size()) - 1; }
};

// near[p] = 1 where a source pixel lies within the disc around pixel p of the row whose column
// distances are c (nu of them), else 0.
void nearSource(const std::int16_t* c, int nu, const Disc& disc, std::int16_t* near) {
    std::fill(near, near + nu, std::int16_t(0));
    for (int d = -disc.reach(); d <= disc.reach(); ++d) {
        const std::int16_t limit = disc.limit[std::size_t(std::abs(d))];
        const int from = std::max(0, -d), to = std::min(nu, nu - d);
        const std::int16_t* __restrict shifted = c + d;
        std::int16_t* __restrict out = near;
        for (int p = from; p < to; ++p)
            out[p] |= std::int16_t(shifted[p] <= limit);
    }
}

// A run of pixels [a, b) along u in row q of a slice.
struct Run {
    int a, b, q;
    std::uint8_t depth;
};

// Union-find over run numbers.
struct Forest {
    std::vector<int> parent;
    void reset(std::size_t n) {
        parent.resize(n);
        std::iota(parent.begin(), parent.end(), 0);
    }
    int find(int x) {
        while (parent[std::size_t(x)] != x) {
            parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
            x = parent[std::size_t(x)];
        }
        return x;
    }
    void unite(int x, int y) {
        x = find(x);
        y = find(y);
        if (x != y)
            parent[std::size_t(std::max(x, y))] = std::min(x, y);
    }
};

// fn(i, j) for every pair of runs of the sorted lists a and b that share a column.
template <typename Fn>
void overlapping(const Run* a, int na, const Run* b, int nb, Fn&& fn) {
    int i = 0, j = 0;
    while (i < na && j < nb) {
        if (a[i].a < b[j].b && b[j].a < a[i].b)
            fn(i, j);
        if (a[i].b < b[j].b)
            ++i;
        else
            ++j;
    }
}

// The runs of 1s in the binary slice image `in` (nu x nv of 0 and 1, rows of nu), row by row;
// rowStart gets nv + 1 offsets. With `depth`, a run's depth is the largest value there.
void sliceRuns(const std::uint8_t* in, const std::uint8_t* depth, int nu, int nv,
               std::vector<Run>& runs, std::vector<int>& rowStart) {
    runs.clear();
    rowStart.assign(std::size_t(nv) + 1, 0);
    for (int q = 0; q < nv; ++q) {
        rowStart[std::size_t(q)] = int(runs.size());
        const std::size_t row = std::size_t(q) * std::size_t(nu);
        const std::uint8_t* end = in + row + nu;
        const std::uint8_t* p = in + row;
        while (p < end) {
            const void* a = std::memchr(p, 1, std::size_t(end - p));
            if (!a)
                break;
            const std::uint8_t* b = static_cast<const std::uint8_t*>(
                std::memchr(a, 0, std::size_t(end - static_cast<const std::uint8_t*>(a))));
            if (!b)
                b = end;
            Run r{int(static_cast<const std::uint8_t*>(a) - in - std::ptrdiff_t(row)),
                  int(b - in - std::ptrdiff_t(row)), q, 0};
            if (depth)
                r.depth = *std::max_element(depth + row + std::size_t(r.a),
                                            depth + row + std::size_t(r.b));
            runs.push_back(r);
            p = b;
        }
    }
    rowStart[std::size_t(nv)] = int(runs.size());
}

// The 6-connected components of a binary volume given slice by slice as runs: image(t, worker,
// bin, depth) fills slice t's binary image (0 and 1) and, when depth is wanted, its values.
struct RunComponents {
    std::vector<std::vector<Run>> runs;      // per slice
    std::vector<std::vector<int>> rowStart;  // per slice: nv + 1 offsets into runs
    std::vector<int> first;                  // per slice: the number of the slice's first run
    std::vector<int> root;                   // per run: the number of its component's first run
    std::vector<std::size_t> size;           // per root: voxels
    std::vector<std::uint8_t> depth;         // per root: the largest value

    std::size_t count() const { return root.size(); }
    std::size_t id(int t, std::size_t n) const { return std::size_t(first[std::size_t(t)]) + n; }
};

template <typename Image>
RunComponents runComponents(const SliceLayout& L, int threads, bool withDepth, Image&& image) {
    RunComponents c;
    c.runs.resize(std::size_t(L.slices));
    c.rowStart.resize(std::size_t(L.slices));
    std::vector<std::vector<std::uint8_t>> bins(static_cast<std::size_t>(threads)),
        depths(static_cast<std::size_t>(threads));
    forEachItem(L.slices, threads, [&](int t, int worker) {
        std::vector<std::uint8_t>& bin = bins[std::size_t(worker)];
        std::vector<std::uint8_t>& depth = depths[std::size_t(worker)];
        bin.resize(L.pixels());
        if (withDepth)
            depth.resize(L.pixels());
        image(t, worker, bin.data(), withDepth ? depth.data() : nullptr);
        sliceRuns(bin.data(), withDepth ? depth.data() : nullptr, L.nu, L.nv,
                  c.runs[std::size_t(t)], c.rowStart[std::size_t(t)]);
    });
    c.first.assign(std::size_t(L.slices) + 1, 0);
    for (int t = 0; t < L.slices; ++t)
        c.first[std::size_t(t) + 1] = c.first[std::size_t(t)] + int(c.runs[std::size_t(t)].size());
    Forest forest;
    forest.reset(std::size_t(c.first.back()));
    for (int t = 0; t < L.slices; ++t) {
        const std::vector<Run>& here = c.runs[std::size_t(t)];
        const std::vector<int>& rows = c.rowStart[std::size_t(t)];
        for (int q = 0; q < L.nv; ++q) {
            const int a0 = rows[std::size_t(q)], a1 = rows[std::size_t(q) + 1];
            if (a0 == a1)
                continue;
            auto join = [&](const std::vector<Run>& other, int otherFirst, int b0, int b1) {
                overlapping(here.data() + a0, a1 - a0, other.data() + b0, b1 - b0,
                            [&](int i, int j) {
                                forest.unite(c.first[std::size_t(t)] + a0 + i, otherFirst + b0 + j);
                            });
            };
            if (q > 0)
                join(here, c.first[std::size_t(t)], rows[std::size_t(q) - 1], a0);
            if (t > 0) {
                const std::vector<int>& before = c.rowStart[std::size_t(t) - 1];
                join(c.runs[std::size_t(t) - 1], c.first[std::size_t(t) - 1],
                     before[std::size_t(q)], before[std::size_t(q) + 1]);
            }
        }
    }
    const std::size_t total = std::size_t(c.first.back());
    c.root.resize(total);
    c.size.assign(total, 0);
    c.depth.assign(total, 0);
    for (int t = 0; t < L.slices; ++t)
        for (std::size_t n = 0; n < c.runs[std::size_t(t)].size(); ++n) {
            const Run& r = c.runs[std::size_t(t)][n];
            const std::size_t id = c.id(t, n);
            const std::size_t top = std::size_t(c.root[id] = forest.find(int(id)));
            c.size[top] += std::size_t(r.b - r.a);
            c.depth[top] = std::max(c.depth[top], r.depth);
        }
    return c;
}

// Writes `label` over the runs of slice t whose component is marked in `chosen` (per root).
void labelRuns(const SliceLayout& L, const RunComponents& c, const std::vector<char>& chosen, int t,
               std::uint8_t label, std::uint8_t* m) {
    for (std::size_t n = 0; n < c.runs[std::size_t(t)].size(); ++n) {
        if (!chosen[std::size_t(c.root[c.id(t, n)])])
            continue;
        const Run& r = c.runs[std::size_t(t)][n];
        for (int p = r.a; p < r.b; ++p)
            m[L.index(t, p, r.q)] = label;
    }
}

// Chessboard dilation of the body by w voxels: kOutsideBody voxels within w voxels (along every
// axis at once) of a kBody voxel become kBodyMargin. Three passes, one per axis, each an OR of
// shifted copies.
void addMargin(std::vector<std::uint8_t>& m, const Grid& g, int w, int threads) {
    if (w <= 0)
        return;
    const int nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
    const std::size_t sx = std::size_t(nx), sy = std::size_t(nx) * std::size_t(ny);
    // out = the voxel's own label where it has one, else kBodyMargin where any of the window's
    // 2w + 1 lines is labelled.
    auto combine = [w](std::uint8_t* __restrict out, const std::uint8_t* const* window,
                       std::size_t n, std::uint8_t* __restrict acc) {
        std::memset(acc, 0, n);
        for (int d = 0; d <= 2 * w; ++d)
            if (const std::uint8_t* __restrict src = window[d])
                for (std::size_t x = 0; x < n; ++x)
                    acc[x] |= src[x];
        for (std::size_t x = 0; x < n; ++x)  // kBodyMargin (2) where unlabelled and near
            out[x] = std::uint8_t(out[x] | (((out[x] == 0) & (acc[x] != 0)) << 1));
    };
    std::vector<std::vector<std::uint8_t>> scratch(static_cast<std::size_t>(threads));
    std::vector<std::vector<std::uint8_t>> accs(static_cast<std::size_t>(threads));
    std::vector<const std::uint8_t*> windows(std::size_t(threads) * std::size_t(2 * w + 1));
    // Along i: each row copied with w zeros either side; the window is that copy shifted.
    forEachItem(nz, threads, [&](int k, int worker) {
        std::vector<std::uint8_t>& tmp = scratch[std::size_t(worker)];
        std::vector<std::uint8_t>& acc = accs[std::size_t(worker)];
        tmp.assign(sx + 2 * std::size_t(w), 0);
        acc.resize(sx);
        const std::uint8_t** window = &windows[std::size_t(worker) * std::size_t(2 * w + 1)];
        for (int j = 0; j < ny; ++j) {
            std::uint8_t* row = m.data() + std::size_t(k) * sy + std::size_t(j) * sx;
            std::memcpy(tmp.data() + w, row, sx);
            for (int d = 0; d <= 2 * w; ++d)
                window[d] = tmp.data() + d;
            combine(row, window, sx, acc.data());
        }
    });
    // Along j: each slice copied; the window is the copy's rows j - w .. j + w.
    forEachItem(nz, threads, [&](int k, int worker) {
        std::vector<std::uint8_t>& tmp = scratch[std::size_t(worker)];
        std::vector<std::uint8_t>& acc = accs[std::size_t(worker)];
        std::uint8_t* slice = m.data() + std::size_t(k) * sy;
        tmp.assign(slice, slice + sy);
        acc.resize(sx);
        const std::uint8_t** window = &windows[std::size_t(worker) * std::size_t(2 * w + 1)];
        for (int j = 0; j < ny; ++j) {
            for (int d = 0; d <= 2 * w; ++d) {
                const int jj = j - w + d;
                window[d] = jj >= 0 && jj < ny ? tmp.data() + std::size_t(jj) * sx : nullptr;
            }
            combine(slice + std::size_t(j) * sx, window, sx, acc.data());
        }
    });
    // Along k: bands of rows, each walked through the slices with the w + 1 slices before (as
    // they were) kept in a ring; the slices after are still as they were.
    const int bandRows =
        std::max(1, std::min(ny, int((std::size_t(1) << 16) / std::max<std::size_t>(sx, 1))));
    const int bands = (ny + bandRows - 1) / bandRows;
    forEachItem(bands, threads, [&](int band, int worker) {
        const int j0 = band * bandRows, j1 = std::min(ny, j0 + bandRows);
        const std::size_t n = std::size_t(j1 - j0) * sx, offset = std::size_t(j0) * sx;
        std::vector<std::uint8_t>& ring = scratch[std::size_t(worker)];
        std::vector<std::uint8_t>& acc = accs[std::size_t(worker)];
        ring.resize(n * std::size_t(w + 1));
        acc.resize(n);
        const std::uint8_t** window = &windows[std::size_t(worker) * std::size_t(2 * w + 1)];
        for (int k = 0; k < nz; ++k) {
            std::uint8_t* here = m.data() + std::size_t(k) * sy + offset;
            std::memcpy(&ring[std::size_t(k % (w + 1)) * n], here, n);
            for (int d = 0; d <= 2 * w; ++d) {
                const int kk = k - w + d;
                if (kk < 0 || kk >= nz)
                    window[d] = nullptr;
                else if (kk <= k)
                    window[d] = &ring[std::size_t(kk % (w + 1)) * n];
                else
                    window[d] = m.data() + std::size_t(kk) * sy + offset;
            }
            combine(here, window, n, acc.data());
        }
    });
}

std::string percent(double f) {
    char buf[32];
    const double pct = 100 * f;
    std::snprintf(buf, sizeof buf, pct > 0 && pct < 0.1 ? "%.2f" : "%.1f", pct);
    return buf;
}

}  // namespace

std::int16_t airValue(const Volume& ct) {
    if (ct.voxels.empty())
        return -1024;
    const std::int16_t lowest = *std::min_element(ct.voxels.begin(), ct.voxels.end());
    return std::max<std::int16_t>(lowest, -1024);
}

BodyMask findBody(const Volume& ct, const BodyMaskOptions& o) {
    const Grid& g = ct.grid;
    const int threads = threadCount(o);
    BodyMask out;
    out.sliceAxis = sliceAxisOf(g);
    const std::size_t count = g.voxelCount();
    out.labels.assign(count, kOutsideBody);
    if (count == 0 || ct.voxels.size() != count)
        return out;
    std::vector<std::uint8_t>& m = out.labels;
    const SliceLayout L(g, out.sliceAxis);
    // Tissue: HU >= threshold, compared as integers.
    const int tissueFrom = int(std::ceil(o.thresholdHu));
    const std::int16_t* hu = ct.voxels.data();
    const std::int16_t tissueFrom16 = std::int16_t(std::clamp(tissueFrom, kVoxelMin, kVoxelMax));

    // A. Per slice: the tissue eroded by the opening's disc (m = 1; pixels beyond the image are
    // not air, so a body cut by the field of view is not eroded there), and 2 where a pixel is also
    // thick: the nearest air along the slice's rows and columns, both ways, at least
    // bodyThicknessMm away (a cross: an inscribed disc of that radius needs as much, a diagonal
    // plate up to 1.4 times less), the image's edge counting as air.
    const Disc opening(o.openingRadiusMm, L.spacingU, L.spacingV);
    {
        const int thickU = int(std::ceil(o.bodyThicknessMm / L.spacingU - 1e-9));
        const int thickV = int(std::ceil(o.bodyThicknessMm / L.spacingV - 1e-9));
        struct Scratch {
            std::vector<std::uint8_t> in, label;
            std::vector<std::int16_t> column, near;
        };
        std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
        forEachItem(L.slices, threads, [&](int t, int worker) {
            Scratch& s = scratch[std::size_t(worker)];
            const std::size_t nu = std::size_t(L.nu);
            s.in.resize(L.pixels());
            L.gather(t, hu, s.in.data(),
                     [tissueFrom16](std::int16_t v) { return std::uint8_t(v >= tissueFrom16); });
            if (!std::memchr(s.in.data(), 1, L.pixels()))
                return;
            s.column.resize(L.pixels());
            columnDistance(s.in.data(), 0, L.nu, L.nv, s.column.data());
            s.near.resize(nu);
            s.label.assign(L.pixels(), 0);
            for (int q = 0; q < L.nv; ++q) {
                const std::size_t row = std::size_t(q) * nu;
                const std::uint8_t* in = s.in.data() + row;
                if (!std::memchr(in, 1, nu))
                    continue;
                const std::int16_t* c = s.column.data() + row;
                nearSource(c, L.nu, opening, s.near.data());
                std::uint8_t* label = s.label.data() + row;
                for (int a = 0; a < L.nu;) {  // each run of tissue
                    if (!in[a]) {
                        ++a;
                        continue;
                    }
                    int b = a;
                    while (b < L.nu && in[b])
                        ++b;
                    for (int p = a; p < b; ++p) {
                        if (s.near[std::size_t(p)])
                            continue;
                        const bool thick = p - a + 1 >= thickU && b - p >= thickU &&
                                           c[p] >= thickV && q + 1 >= thickV && L.nv - q >= thickV;
                        label[p] = thick ? 2 : 1;
                    }
                    a = b;
                }
            }
            L.scatter(t, s.label.data(), m.data());
        });
    }

    // B. The eroded tissue's 6-connected components, from its runs along u: the largest and every
    // thick one (with a pixel of 2, and at least as many voxels as a disc of bodyThicknessMm in one
    // slice) are the body's (m = kBody), the rest is cleared.
    {
        const RunComponents c = runComponents(
            L, threads, true, [&](int t, int, std::uint8_t* bin, std::uint8_t* depth) {
                L.gather(t, m.data(), depth, [](std::uint8_t v) { return v; });
                const std::size_t n = L.pixels();
                for (std::size_t px = 0; px < n; ++px)
                    bin[px] = depth[px] != 0;
            });
        std::size_t largest = 0;
        for (std::size_t id = 0; id < c.count(); ++id) {
            if (std::size_t(c.root[id]) != id)
                continue;
            ++out.candidates;
            if (c.size[id] > c.size[largest])
                largest = id;
        }
        const double discVoxels =
            3.14159265358979 * o.bodyThicknessMm * o.bodyThicknessMm / (L.spacingU * L.spacingV);
        std::vector<char> keep(c.count(), 0);
        for (std::size_t id = 0; id < c.count(); ++id)
            if (std::size_t(c.root[id]) == id &&
                (id == largest || (c.depth[id] >= 2 && double(c.size[id]) >= discVoxels))) {
                keep[id] = 1;
                ++out.keptCandidates;
            }
        std::fill(m.begin(), m.end(), std::uint8_t(kOutsideBody));
        forEachItem(L.slices, threads,
                    [&](int t, int) { labelRuns(L, c, keep, t, kBody, m.data()); });
    }

    // C. Per slice, the opening completed: tissue within the disc around a kept pixel is body.
    if (out.keptCandidates > 0) {
        struct Scratch {
            std::vector<std::uint8_t> label, in;
            std::vector<std::int16_t> column, near;
        };
        std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
        forEachItem(L.slices, threads, [&](int t, int worker) {
            Scratch& s = scratch[std::size_t(worker)];
            const std::size_t nu = std::size_t(L.nu);
            s.label.resize(L.pixels());
            L.gather(t, m.data(), s.label.data(), [](std::uint8_t v) { return v; });
            if (!std::memchr(s.label.data(), kBody, L.pixels()))
                return;
            s.in.resize(L.pixels());
            L.gather(t, hu, s.in.data(),
                     [tissueFrom16](std::int16_t v) { return std::uint8_t(v >= tissueFrom16); });
            s.column.resize(L.pixels());
            columnDistance(s.label.data(), kBody, L.nu, L.nv, s.column.data());
            s.near.resize(nu);
            for (int q = 0; q < L.nv; ++q) {
                const std::size_t row = std::size_t(q) * nu;
                const std::int16_t* c = s.column.data() + row;
                if (*std::min_element(c, c + nu) > opening.limit[0])
                    continue;
                nearSource(c, L.nu, opening, s.near.data());
                for (std::size_t p = 0; p < nu; ++p)
                    if (s.near[p] && s.in[row + p])
                        s.label[row + p] = kBody;
            }
            L.scatter(t, s.label.data(), m.data());
        });
    }

    // C'. What the opening alone detached from the body (tissue outside it, touching it) returns
    // where it is small (under keepDetachedCm3: an ear's rim, a skin fold, a thin bone, a cable on
    // the skin); a large one (the table, a head holder's wall) stays outside, whole.
    if (out.keptCandidates > 0) {
        const RunComponents c =
            runComponents(L, threads, false, [&](int t, int, std::uint8_t* bin, std::uint8_t*) {
                L.gather(t, hu, bin, [tissueFrom16](std::int16_t v) {
                    return std::uint8_t(v >= tissueFrom16);
                });
                std::size_t px = 0;
                for (int q = 0; q < L.nv; ++q)
                    for (int p = 0; p < L.nu; ++p, ++px)
                        if (bin[px] && m[L.index(t, p, q)] == kBody)
                            bin[px] = 0;
            });
        // Per run: how many of its voxels have a face neighbour in the body.
        std::vector<std::uint32_t> contact(c.count(), 0);
        forEachItem(L.slices, threads, [&](int t, int) {
            for (std::size_t n = 0; n < c.runs[std::size_t(t)].size(); ++n) {
                const Run& r = c.runs[std::size_t(t)][n];
                auto body = [&](int tt, int p, int q) {
                    return tt >= 0 && tt < L.slices && p >= 0 && p < L.nu && q >= 0 && q < L.nv &&
                           m[L.index(tt, p, q)] == kBody;
                };
                std::uint32_t touching = 0;
                for (int p = r.a; p < r.b; ++p)
                    touching += body(t, p, r.q - 1) || body(t, p, r.q + 1) || body(t - 1, p, r.q) ||
                                body(t + 1, p, r.q) || (p == r.a && body(t, p - 1, r.q)) ||
                                (p == r.b - 1 && body(t, p + 1, r.q));
                contact[c.id(t, n)] = touching;
            }
        });
        std::vector<std::size_t> touching(c.count(), 0);
        for (std::size_t id = 0; id < c.count(); ++id)
            touching[std::size_t(c.root[id])] += contact[id];
        const double voxelMm3 = g.spacing[0] * g.spacing[1] * g.spacing[2];
        std::vector<char> back(c.count(), 0);
        for (std::size_t id = 0; id < c.count(); ++id)
            back[id] = touching[id] > 0 &&
                       (double(c.size[id]) * voxelMm3 < o.keepDetachedCm3 * 1000 ||
                        double(touching[id]) >= o.keepContactFraction * double(c.size[id]));
        for (std::size_t id = 0; id < c.count(); ++id)
            if (back[id] && std::size_t(c.root[id]) == id)
                ++out.returnedParts;
        forEachItem(L.slices, threads,
                    [&](int t, int) { labelRuns(L, c, back, t, kBody, m.data()); });
    }

    // D. Per slice: the body's holes filled. The runs of what is not body, joined with those of
    // the row before that share a column (4-connected); a group that reaches the slice's edge is
    // outside, every other group a hole (lungs, airways, bowel gas).
    {
        struct Scratch {
            std::vector<std::uint8_t> image;
            std::vector<Run> runs;
            std::vector<int> rowStart;
            std::vector<char> edge;
            Forest forest;
        };
        std::vector<Scratch> scratch(static_cast<std::size_t>(threads));
        forEachItem(L.slices, threads, [&](int t, int worker) {
            Scratch& s = scratch[std::size_t(worker)];
            s.image.resize(L.pixels());  // 1 where not body
            L.gather(t, m.data(), s.image.data(),
                     [](std::uint8_t v) { return std::uint8_t(v != kBody); });
            if (!std::memchr(s.image.data(), 0, L.pixels()))
                return;
            sliceRuns(s.image.data(), nullptr, L.nu, L.nv, s.runs, s.rowStart);
            const int n = int(s.runs.size());
            s.forest.reset(std::size_t(n));
            for (int q = 1; q < L.nv; ++q) {
                const int a0 = s.rowStart[std::size_t(q)], a1 = s.rowStart[std::size_t(q) + 1];
                const int b0 = s.rowStart[std::size_t(q) - 1];
                overlapping(s.runs.data() + a0, a1 - a0, s.runs.data() + b0, a0 - b0,
                            [&](int i, int j) { s.forest.unite(a0 + i, b0 + j); });
            }
            s.edge.assign(std::size_t(n), 0);
            for (int r = 0; r < n; ++r) {
                const Run& run = s.runs[std::size_t(r)];
                if (run.q == 0 || run.q == L.nv - 1 || run.a == 0 || run.b == L.nu)
                    s.edge[std::size_t(s.forest.find(r))] = 1;
            }
            bool holes = false;
            for (int r = 0; r < n; ++r) {
                if (s.edge[std::size_t(s.forest.find(r))])
                    continue;
                const Run& run = s.runs[std::size_t(r)];
                std::memset(
                    s.image.data() + std::size_t(run.q) * std::size_t(L.nu) + std::size_t(run.a), 0,
                    std::size_t(run.b - run.a));
                holes = true;
            }
            if (!holes)
                return;
            std::uint8_t* __restrict im = s.image.data();
            const std::size_t pixels = L.pixels();
            for (std::size_t px = 0; px < pixels; ++px)
                im[px] = im[px] ? kOutsideBody : kBody;
            L.scatter(t, s.image.data(), m.data());
        });
    }

    // E. The margin that keeps the skin's partial-volume voxels.
    addMargin(m, g, o.marginVoxels, threads);

    std::vector<std::array<std::size_t, 3>> counts(std::size_t(threads), {0, 0, 0});
    forEachItem(g.dims[2], threads, [&](int k, int worker) {
        std::size_t t = 0, body = 0, outside = 0;  // in registers: a store to c might alias m
        const std::size_t nx = std::size_t(g.dims[0]);
        for (int j = 0; j < g.dims[1]; ++j) {
            const std::size_t row = (std::size_t(k) * std::size_t(g.dims[1]) + std::size_t(j)) * nx;
            const std::int16_t* __restrict values = hu + row;
            const std::uint8_t* __restrict labels = m.data() + row;
            std::uint32_t rt = 0, rb = 0, ro = 0;
            for (std::size_t i = 0; i < nx; ++i) {
                const std::uint32_t isTissue = values[i] >= tissueFrom16,
                                    isBody = labels[i] == kBody;
                rt += isTissue;
                rb += isBody;
                ro += isTissue & (isBody ^ 1u);
            }
            t += rt;
            body += rb;
            outside += ro;
        }
        std::array<std::size_t, 3>& c = counts[std::size_t(worker)];
        c[0] += t;
        c[1] += body;
        c[2] += outside;
    });
    for (const auto& c : counts) {
        out.tissueVoxels += c[0];
        out.bodyVoxels += c[1];
        out.tissueOutside += c[2];
    }
    return out;
}

BodyRemoval removeOutsideBody(Volume& ct, const BodyMaskOptions& o) {
    const auto start = std::chrono::steady_clock::now();
    BodyRemoval r;
    r.thresholdHu = o.thresholdHu;
    r.air = airValue(ct);
    const BodyMask mask = findBody(ct, o);
    r.tissueVoxels = mask.tissueVoxels;
    const int tissueFrom = int(std::ceil(o.thresholdHu));
    const int threads = threadCount(o);
    const std::size_t plane = std::size_t(ct.grid.dims[0]) * std::size_t(ct.grid.dims[1]);
    std::vector<std::array<std::size_t, 2>> counts(std::size_t(threads), {0, 0});
    if (mask.labels.size() == ct.voxels.size())
        forEachItem(ct.grid.dims[2], threads, [&](int k, int worker) {
            std::size_t removed = 0, changed = 0;
            const std::int16_t air = r.air,
                               from16 = std::int16_t(std::clamp(tissueFrom, kVoxelMin, kVoxelMax));
            const std::size_t nx = std::size_t(ct.grid.dims[0]);
            for (int j = 0; j < ct.grid.dims[1]; ++j) {
                const std::size_t row = std::size_t(k) * plane + std::size_t(j) * nx;
                const std::uint8_t* __restrict labels = mask.labels.data() + row;
                std::int16_t* __restrict voxels = ct.voxels.data() + row;
                std::uint32_t rowRemoved = 0, rowChanged = 0;
                for (std::size_t i = 0; i < nx; ++i) {
                    const std::int16_t v = voxels[i];
                    const std::uint32_t t = v >= from16;
                    const std::uint32_t keep =
                        (labels[i] == kBody) | ((labels[i] == kBodyMargin) & (t ^ 1u));
                    rowRemoved += t & (keep ^ 1u);
                    rowChanged += (keep ^ 1u) & std::uint32_t(v != air);
                    voxels[i] = keep ? v : air;
                }
                removed += rowRemoved;
                changed += rowChanged;
            }
            counts[std::size_t(worker)][0] += removed;
            counts[std::size_t(worker)][1] += changed;
        });
    for (const auto& c : counts) {
        r.removedTissue += c[0];
        r.changedVoxels += c[1];
    }
    r.removedFraction = r.tissueVoxels ? double(r.removedTissue) / double(r.tissueVoxels) : 0.0;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // In the volume's own values where they are not HU (segmentation/ValueScale.h).
    const std::string unit = showsHounsfield(ct) ? " HU" : "";
    const std::string hu = std::to_string(int(std::lround(o.thresholdHu))) + unit;
    if (r.tissueVoxels == 0)
        r.notice = "table removal: nothing removed, no voxel is at or above " + hu;
    else if (r.removedTissue == 0)
        r.notice = "table removal: nothing removed, all " + std::to_string(r.tissueVoxels) +
                   " voxels at or above " + hu + " are connected to the body";
    else
        r.notice = "table removal: removed " + percent(r.removedFraction) +
                   " % of the voxels at or above " + hu + " (" + std::to_string(r.removedTissue) +
                   " of " + std::to_string(r.tissueVoxels) +
                   ") as not connected to the body (table, holder, cables); set to " +
                   std::to_string(r.air) + unit;
    r.reconstruction = r.removedTissue == 0
                           ? "table removal: nothing removed"
                           : "table removed (" + percent(r.removedFraction) + " % of the tissue)";
    return r;
}

}  // namespace clearview::seg
