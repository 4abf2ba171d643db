#include "segmentation/EditHistory.h"

#include <algorithm>
#include <bit>
#include <limits>
#include <mutex>

#include "core/Error.h"
#include "core/Parallel.h"

namespace clearview::seg {

namespace {

// Flips bits [s, s + n) of a run of words.
void flipBits(uint64_t* words, std::size_t s, std::size_t n) {
    while (n > 0) {
        const std::size_t w = s >> 6, b = s & 63;
        const std::size_t take = std::min<std::size_t>(n, 64 - b);
        const uint64_t bits = take == 64 ? ~uint64_t(0) : ((uint64_t(1) << take) - 1) << b;
        words[w] ^= bits;
        s += take;
        n -= take;
    }
}

}  // namespace

std::size_t MaskDiff::boxVoxels() const {
    if (changed_ == 0)
        return 0;
    return std::size_t(j1_ - j0_ + 1) * std::size_t(k1_ - k0_ + 1) * std::size_t(w1_ - w0_ + 1) *
           64;
}

MaskDiff MaskDiff::between(const BitMask& before, const BitMask& after) {
    if (before.dims() != after.dims())
        throw InputError("an edit's masks before and after lie on different grids");
    MaskDiff d;
    d.dims_ = before.dims();
    const int nj = before.dims()[1], words = before.wordsPerRow();
    // The box of the changed words, and how many voxels changed.
    std::mutex lock;
    int j0 = nj, j1 = -1, k0 = before.dims()[2], k1 = -1, w0 = words, w1 = -1;
    std::size_t changed = 0;
    parallelFor(before.rows(), before.words().size() * 64, [&](int r0, int r1) {
        int a0 = nj, a1 = -1, b0 = std::numeric_limits<int>::max(), b1 = -1, c0 = words, c1 = -1;
        std::size_t n = 0;
        for (int r = r0; r < r1; ++r) {
            const uint64_t *x = before.row(r), *y = after.row(r);
            for (int w = 0; w < words; ++w)
                if (const uint64_t v = x[w] ^ y[w]) {
                    n += std::size_t(std::popcount(v));
                    c0 = std::min(c0, w);
                    c1 = std::max(c1, w);
                    a0 = std::min(a0, r % nj);
                    a1 = std::max(a1, r % nj);
                    b0 = std::min(b0, r / nj);
                    b1 = std::max(b1, r / nj);
                }
        }
        const std::lock_guard<std::mutex> hold(lock);
        changed += n;
        j0 = std::min(j0, a0);
        j1 = std::max(j1, a1);
        k0 = std::min(k0, b0);
        k1 = std::max(k1, b1);
        w0 = std::min(w0, c0);
        w1 = std::max(w1, c1);
    });
    d.changed_ = changed;
    if (changed == 0)
        return d;
    d.j0_ = j0;
    d.j1_ = j1;
    d.k0_ = k0;
    d.k1_ = k1;
    d.w0_ = w0;
    d.w1_ = w1;
    const int boxWords = w1 - w0 + 1, boxRows = (j1 - j0 + 1) * (k1 - k0 + 1);
    auto boxRow = [&](const BitMask& m, int b) {
        return m.row(j0 + b % (j1 - j0 + 1), k0 + b / (j1 - j0 + 1)) + w0;
    };
    // Runs of flipped voxels, counted first: they are kept only when smaller than the box's bits.
    std::vector<std::size_t> runsIn(std::size_t(boxRows) + 1, 0);
    parallelFor(boxRows, std::size_t(boxRows) * boxWords * 64, [&](int b0, int b1) {
        for (int b = b0; b < b1; ++b) {
            const uint64_t *x = boxRow(before, b), *y = boxRow(after, b);
            std::size_t n = 0;
            uint64_t carry = 0;
            for (int w = 0; w < boxWords; ++w) {
                const uint64_t v = x[w] ^ y[w];
                n += std::size_t(std::popcount(v & ~((v << 1) | carry)));
                carry = v >> 63;
            }
            runsIn[std::size_t(b) + 1] = n;
        }
    });
    for (int b = 0; b < boxRows; ++b)
        runsIn[std::size_t(b) + 1] += runsIn[std::size_t(b)];
    const std::size_t runs = runsIn.back();
    const std::size_t boxBits = std::size_t(boxRows) * std::size_t(boxWords) * 64;
    const bool asRuns =
        boxBits < (std::size_t(1) << 32) &&
        runs * 2 * sizeof(uint32_t) < std::size_t(boxRows) * boxWords * sizeof(uint64_t);
    if (asRuns) {
        d.runs_.resize(runs * 2);
        parallelFor(boxRows, std::size_t(boxRows) * boxWords * 64, [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                const uint64_t *x = boxRow(before, b), *y = boxRow(after, b);
                std::size_t at = runsIn[std::size_t(b)] * 2;
                const std::size_t base = std::size_t(b) * std::size_t(boxWords) * 64;
                int start = -1;
                for (int w = 0; w < boxWords; ++w) {
                    uint64_t v = x[w] ^ y[w];
                    for (int bit = 0; bit < 64;) {
                        // Skip to the next change of state within the word.
                        const uint64_t rest = (start < 0 ? v : ~v) >> bit;
                        if (rest == 0)
                            break;
                        bit += std::countr_zero(rest);
                        if (start < 0) {
                            start = w * 64 + bit;
                        } else {
                            d.runs_[at++] = uint32_t(base + std::size_t(start));
                            d.runs_[at++] = uint32_t(w * 64 + bit - start);
                            start = -1;
                        }
                    }
                }
                if (start >= 0) {
                    d.runs_[at++] = uint32_t(base + std::size_t(start));
                    d.runs_[at++] = uint32_t(boxWords * 64 - start);
                }
            }
        });
    } else {
        d.bits_.resize(std::size_t(boxRows) * std::size_t(boxWords));
        parallelFor(boxRows, std::size_t(boxRows) * boxWords * 64, [&](int b0, int b1) {
            for (int b = b0; b < b1; ++b) {
                const uint64_t *x = boxRow(before, b), *y = boxRow(after, b);
                uint64_t* out = d.bits_.data() + std::size_t(b) * std::size_t(boxWords);
                for (int w = 0; w < boxWords; ++w)
                    out[w] = x[w] ^ y[w];
            }
        });
    }
    return d;
}

void MaskDiff::flip(BitMask& mask) const {
    if (changed_ == 0)
        return;
    if (mask.dims() != dims_)
        throw InputError("an undo step belongs to a segment on another grid");
    const int nj = j1_ - j0_ + 1, boxWords = w1_ - w0_ + 1;
    const int boxRows = nj * (k1_ - k0_ + 1);
    auto boxRow = [&](int b) { return mask.row(j0_ + b % nj, k0_ + b / nj) + w0_; };
    if (!runs_.empty()) {
        const std::size_t rowBits = std::size_t(boxWords) * 64;
        for (std::size_t n = 0; n + 1 < runs_.size(); n += 2) {
            const std::size_t s = runs_[n];
            flipBits(boxRow(int(s / rowBits)), s % rowBits, runs_[n + 1]);
        }
        return;
    }
    parallelFor(boxRows, std::size_t(boxRows) * boxWords * 64, [&](int b0, int b1) {
        for (int b = b0; b < b1; ++b) {
            uint64_t* row = boxRow(b);
            const uint64_t* x = bits_.data() + std::size_t(b) * std::size_t(boxWords);
            for (int w = 0; w < boxWords; ++w)
                row[w] ^= x[w];
        }
    });
}

std::size_t EditStep::bytes() const {
    std::size_t n = what.size();
    for (const auto& [id, diff] : changes)
        n += sizeof(id) + sizeof(MaskDiff) + diff.bytes();
    return n;
}

void EditHistory::record(EditStep step) {
    step.changes.erase(std::remove_if(step.changes.begin(), step.changes.end(),
                                      [](const auto& c) { return c.second.empty(); }),
                       step.changes.end());
    if (step.changes.empty())
        return;
    steps_.resize(done_);
    steps_.push_back(std::move(step));
    done_ = steps_.size();
    while (steps_.size() > 1 && bytes() > budget_) {
        steps_.erase(steps_.begin());
        --done_;
    }
}

std::vector<int> EditHistory::undo(const std::function<BitMask&(int)>& maskOf) {
    if (!canUndo())
        return {};
    const EditStep& s = steps_[done_ - 1];
    std::vector<int> ids;
    for (std::size_t n = s.changes.size(); n-- > 0;) {  // the last change first
        const auto& [id, diff] = s.changes[n];
        diff.flip(maskOf(id));
        ids.push_back(id);
    }
    --done_;
    return ids;
}

std::vector<int> EditHistory::redo(const std::function<BitMask&(int)>& maskOf) {
    if (!canRedo())
        return {};
    const EditStep& s = steps_[done_];
    std::vector<int> ids;
    for (const auto& [id, diff] : s.changes) {
        diff.flip(maskOf(id));
        ids.push_back(id);
    }
    ++done_;
    return ids;
}

std::size_t EditHistory::bytes() const {
    std::size_t n = 0;
    for (const EditStep& s : steps_)
        n += s.bytes();
    return n;
}

void EditHistory::forget(int id) {
    // Each segment's changes undo on their own, whatever the others did: the segment's are taken
    // out of every step, and the steps left empty go.
    for (std::size_t i = steps_.size(); i-- > 0;) {
        auto& c = steps_[i].changes;
        c.erase(std::remove_if(c.begin(), c.end(), [id](const auto& x) { return x.first == id; }),
                c.end());
        if (c.empty()) {
            steps_.erase(steps_.begin() + long(i));
            if (i < done_)
                --done_;
        }
    }
}

}  // namespace clearview::seg
