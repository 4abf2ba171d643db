// A binary mask on a CT grid, one bit per voxel: the segment being made or edited (the Segment
// Editor's working form, shared by the window and the CLI; segmentation/SegmentEditing.h holds the
// operations on it).
//
// Why bits, not bytes: a 512x512x600 CT has 157 M voxels; a byte mask of it is 157 MB per segment,
// a bit mask 20 MB, so a few segments, their undo steps (segmentation/EditHistory.h) and a preview
// fit beside the CT; and every whole-mask operation (logical operators, masking, undo, counting)
// runs over 64 voxels a machine word. Each row of voxels (fixed j, k) starts on a word of its own
// and the bits past the row's end stay 0: a row is a short array of words, rows never share a
// word, so the operations work rows on different threads without locks and find runs of voxels
// (component labelling, scissors, brushes) a word at a time.
//
// Voxel (i, j, k) is bit i % 64 of word rowWord(j, k) + i / 64. The grid is the CT's (LPS mm),
// which every operation taking millimetres or LPS points reads.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/Grid.h"
#include "core/LabelMap.h"
#include "segmentation/LabelOps.h"

namespace clearview::seg {

class BitMask {
  public:
    BitMask() = default;
    // All voxels clear. Throws InputError for a grid without voxels.
    explicit BitMask(const Grid& grid);

    const Grid& grid() const { return grid_; }
    const std::array<int, 3>& dims() const { return grid_.dims; }
    int wordsPerRow() const { return wordsPerRow_; }
    int rows() const { return grid_.dims[1] * grid_.dims[2]; }  // rows (j, k), j fastest
    std::size_t rowWord(int j, int k) const {
        return (std::size_t(k) * std::size_t(grid_.dims[1]) + std::size_t(j)) *
               std::size_t(wordsPerRow_);
    }
    uint64_t* row(int j, int k) { return words_.data() + rowWord(j, k); }
    const uint64_t* row(int j, int k) const { return words_.data() + rowWord(j, k); }
    // Row r = j + k * dims[1].
    uint64_t* row(int r) { return words_.data() + std::size_t(r) * std::size_t(wordsPerRow_); }
    const uint64_t* row(int r) const {
        return words_.data() + std::size_t(r) * std::size_t(wordsPerRow_);
    }
    std::vector<uint64_t>& words() { return words_; }
    const std::vector<uint64_t>& words() const { return words_; }

    bool get(int i, int j, int k) const { return (row(j, k)[i >> 6] >> (i & 63)) & 1u; }
    void set(int i, int j, int k, bool on = true) {
        uint64_t& w = row(j, k)[i >> 6];
        const uint64_t bit = uint64_t(1) << (i & 63);
        w = on ? (w | bit) : (w & ~bit);
    }
    bool contains(const std::array<int, 3>& v) const {
        return v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < grid_.dims[0] &&
               v[1] < grid_.dims[1] && v[2] < grid_.dims[2];
    }

    // The set voxels (every core).
    std::size_t count() const;
    bool any() const;
    void clear();
    // The word mask of the valid bits of a row's last word (all ones when the row fills it).
    uint64_t lastWordBits() const { return lastWordBits_; }
    // The memory the bits take.
    std::size_t bytes() const { return words_.size() * sizeof(uint64_t); }

    // Same grid (dims, and placement within 1e-3 mm).
    bool sameGrid(const BitMask& o) const { return grid_.sameAs(o.grid_); }
    bool operator==(const BitMask& o) const {
        return grid_.dims == o.grid_.dims && words_ == o.words_;
    }

  private:
    Grid grid_;
    int wordsPerRow_ = 0;
    uint64_t lastWordBits_ = ~uint64_t(0);
    std::vector<uint64_t> words_;
};

// ---- Whole masks (every core). `b` must lie on `a`'s grid (dims equal; InputError otherwise).
void unite(BitMask& a, const BitMask& b);      // a |= b     (logical add)
void subtract(BitMask& a, const BitMask& b);   // a &= ~b    (logical subtract)
void intersect(BitMask& a, const BitMask& b);  // a &= b     (logical intersect)
void invert(BitMask& a);                       // every voxel of the grid flipped

// The index box (inclusive) of the set voxels; empty for an empty mask.
std::optional<IndexBox> maskBounds(const BitMask& mask);

// Voxel count, volume and centre, for the segment list, --info and the CLI's messages.
struct MaskStats {
    std::size_t voxels = 0;
    double volumeMl = 0;  // voxels x the voxel's volume (mm^3) / 1000
    Vec3 centroidLps;     // mean of the set voxels' centres, LPS mm (the grid's origin when empty)
};
MaskStats maskStats(const BitMask& mask);
// One voxel's volume in mL.
double voxelMl(const Grid& grid);

// The voxels of a label map that carry any of `values` in any layer, on the map's grid.
BitMask maskOfLabels(const LabelMap& map, const std::vector<int>& values);
// Sets `value` in `layer` (one of a label map's layers on the mask's grid) where the mask is set
// and clears it elsewhere.
void writeLabel(const BitMask& mask, uint16_t value, std::vector<uint16_t>& layer);
// Whether the mask is set anywhere `layer` holds a label other than 0 and `except`.
bool overlapsLabels(const BitMask& mask, const std::vector<uint16_t>& layer, uint16_t except = 0);

}  // namespace clearview::seg
