#include "segmentation/BitMask.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <limits>
#include <mutex>

#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Parallel.h"

namespace clearview::seg {

namespace {

void checkSameDims(const BitMask& a, const BitMask& b) {
    if (a.dims() != b.dims())
        throw InputError("two segments on different grids cannot be combined (" +
                         std::to_string(a.dims()[0]) + "x" + std::to_string(a.dims()[1]) + "x" +
                         std::to_string(a.dims()[2]) + " and " + std::to_string(b.dims()[0]) + "x" +
                         std::to_string(b.dims()[1]) + "x" + std::to_string(b.dims()[2]) +
                         " voxels)");
}

// f(first word, end word) over all words, in parallel; 64 voxels a word.
template <typename F>
void forWords(const BitMask& m, F&& f) {
    const std::size_t n = m.words().size();
    const int rows = m.rows();
    const std::size_t perRow = std::size_t(m.wordsPerRow());
    parallelFor(rows, n * 64,
                [&](int r0, int r1) { f(std::size_t(r0) * perRow, std::size_t(r1) * perRow); });
}

}  // namespace

BitMask::BitMask(const Grid& grid) : grid_(grid) {
    if (grid.dims[0] < 1 || grid.dims[1] < 1 || grid.dims[2] < 1)
        throw InputError("a segment needs a grid of at least one voxel");
    wordsPerRow_ = (grid.dims[0] + 63) / 64;
    const int tail = grid.dims[0] % 64;
    lastWordBits_ = tail == 0 ? ~uint64_t(0) : (uint64_t(1) << tail) - 1;
    words_ = freshVector<uint64_t>(std::size_t(wordsPerRow_) * std::size_t(grid.dims[1]) *
                                   std::size_t(grid.dims[2]));
}

std::size_t BitMask::count() const {
    std::atomic<std::size_t> total{0};
    forWords(*this, [&](std::size_t w0, std::size_t w1) {
        std::size_t n = 0;
        for (std::size_t w = w0; w < w1; ++w)
            n += std::size_t(std::popcount(words_[w]));
        total += n;
    });
    return total.load();
}

bool BitMask::any() const {
    return std::any_of(words_.begin(), words_.end(), [](uint64_t w) { return w != 0; });
}

void BitMask::clear() {
    forWords(*this, [&](std::size_t w0, std::size_t w1) {
        std::fill(words_.begin() + long(w0), words_.begin() + long(w1), 0);
    });
}

void unite(BitMask& a, const BitMask& b) {
    checkSameDims(a, b);
    std::vector<uint64_t>& x = a.words();
    const std::vector<uint64_t>& y = b.words();
    forWords(a, [&](std::size_t w0, std::size_t w1) {
        for (std::size_t w = w0; w < w1; ++w)
            x[w] |= y[w];
    });
}

void subtract(BitMask& a, const BitMask& b) {
    checkSameDims(a, b);
    std::vector<uint64_t>& x = a.words();
    const std::vector<uint64_t>& y = b.words();
    forWords(a, [&](std::size_t w0, std::size_t w1) {
        for (std::size_t w = w0; w < w1; ++w)
            x[w] &= ~y[w];
    });
}

void intersect(BitMask& a, const BitMask& b) {
    checkSameDims(a, b);
    std::vector<uint64_t>& x = a.words();
    const std::vector<uint64_t>& y = b.words();
    forWords(a, [&](std::size_t w0, std::size_t w1) {
        for (std::size_t w = w0; w < w1; ++w)
            x[w] &= y[w];
    });
}

void invert(BitMask& a) {
    std::vector<uint64_t>& x = a.words();
    const std::size_t perRow = std::size_t(a.wordsPerRow());
    const uint64_t last = a.lastWordBits();
    forWords(a, [&](std::size_t w0, std::size_t w1) {
        for (std::size_t w = w0; w < w1; ++w)
            x[w] = ~x[w] & ((w % perRow) + 1 == perRow ? last : ~uint64_t(0));
    });
}

std::optional<IndexBox> maskBounds(const BitMask& m) {
    const auto& d = m.dims();
    const IndexBox none{{std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                         std::numeric_limits<int>::max()},
                        {-1, -1, -1}};
    IndexBox box = none;
    std::mutex lock;
    parallelFor(d[2], m.words().size() * 64, [&](int k0, int k1) {
        IndexBox b = none;
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < d[1]; ++j) {
                const uint64_t* r = m.row(j, k);
                int first = -1, last = -1;
                for (int w = 0; w < m.wordsPerRow(); ++w)
                    if (r[w]) {
                        if (first < 0)
                            first = w * 64 + std::countr_zero(r[w]);
                        last = w * 64 + 63 - std::countl_zero(r[w]);
                    }
                if (first < 0)
                    continue;
                b.lo[0] = std::min(b.lo[0], first);
                b.hi[0] = std::max(b.hi[0], last);
                b.lo[1] = std::min(b.lo[1], j);
                b.hi[1] = std::max(b.hi[1], j);
                b.lo[2] = std::min(b.lo[2], k);
                b.hi[2] = std::max(b.hi[2], k);
            }
        const std::lock_guard<std::mutex> hold(lock);
        for (int a = 0; a < 3; ++a) {
            box.lo[a] = std::min(box.lo[a], b.lo[a]);
            box.hi[a] = std::max(box.hi[a], b.hi[a]);
        }
    });
    if (box.hi[0] < 0)
        return std::nullopt;
    return box;
}

double voxelMl(const Grid& g) {
    return g.spacing.x * g.spacing.y * g.spacing.z / 1000.0;
}

MaskStats maskStats(const BitMask& m) {
    const auto& d = m.dims();
    std::mutex lock;
    std::size_t voxels = 0;
    double sum[3] = {0, 0, 0};
    parallelFor(d[2], m.words().size() * 64, [&](int k0, int k1) {
        std::size_t n = 0;
        double s[3] = {0, 0, 0};
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < d[1]; ++j) {
                const uint64_t* r = m.row(j, k);
                std::size_t inRow = 0;
                double iSum = 0;
                for (int w = 0; w < m.wordsPerRow(); ++w)
                    for (uint64_t x = r[w]; x; x &= x - 1) {
                        ++inRow;
                        iSum += w * 64 + std::countr_zero(x);
                    }
                n += inRow;
                s[0] += iSum;
                s[1] += double(inRow) * j;
                s[2] += double(inRow) * k;
            }
        const std::lock_guard<std::mutex> hold(lock);
        voxels += n;
        for (int a = 0; a < 3; ++a)
            sum[a] += s[a];
    });
    MaskStats out;
    out.voxels = voxels;
    out.volumeMl = double(voxels) * voxelMl(m.grid());
    out.centroidLps = voxels == 0
                          ? m.grid().origin
                          : m.grid().indexToLps(Vec3{sum[0], sum[1], sum[2]} / double(voxels));
    return out;
}

BitMask maskOfLabels(const LabelMap& map, const std::vector<int>& values) {
    BitMask out(map.grid);
    const std::vector<bool> wanted = labelSet(values);
    const auto& d = map.grid.dims;
    parallelFor(out.rows(), map.labels.size() * (1 + map.moreLayers.size()), [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            uint64_t* row = out.row(r);
            const std::size_t base = std::size_t(r) * std::size_t(d[0]);
            for (int i = 0; i < d[0]; ++i)
                if (map.carries(base + std::size_t(i), wanted))
                    row[i >> 6] |= uint64_t(1) << (i & 63);
        }
    });
    return out;
}

void writeLabel(const BitMask& m, uint16_t value, std::vector<uint16_t>& layer) {
    const auto& d = m.dims();
    if (layer.size() != std::size_t(d[0]) * std::size_t(d[1]) * std::size_t(d[2]))
        throw InputError("a label layer of another size than the segment's grid");
    parallelFor(m.rows(), layer.size(), [&](int r0, int r1) {
        for (int r = r0; r < r1; ++r) {
            const uint64_t* row = m.row(r);
            uint16_t* out = layer.data() + std::size_t(r) * std::size_t(d[0]);
            for (int i = 0; i < d[0]; ++i) {
                const bool on = (row[i >> 6] >> (i & 63)) & 1u;
                if (on)
                    out[i] = value;
                else if (out[i] == value)
                    out[i] = 0;
            }
        }
    });
}

bool overlapsLabels(const BitMask& m, const std::vector<uint16_t>& layer, uint16_t except) {
    const auto& d = m.dims();
    std::atomic<bool> found{false};
    parallelFor(m.rows(), layer.size(), [&](int r0, int r1) {
        for (int r = r0; r < r1 && !found.load(std::memory_order_relaxed); ++r) {
            const uint64_t* row = m.row(r);
            const uint16_t* l = layer.data() + std::size_t(r) * std::size_t(d[0]);
            for (int w = 0; w < m.wordsPerRow(); ++w)
                for (uint64_t x = row[w]; x; x &= x - 1) {
                    const uint16_t v = l[w * 64 + std::countr_zero(x)];
                    if (v != 0 && v != except) {
                        found = true;
                        return;
                    }
                }
        }
    });
    return found.load();
}

}  // namespace clearview::seg
