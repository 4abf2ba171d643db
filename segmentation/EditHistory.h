// Undo and redo of segment edits, per stroke (a brush drag, a threshold applied, a scissors cut,
// one rule): each step holds, per segment it changed, which voxels flipped, never a copy of the
// mask. A step is kept as runs of flipped voxels or as a bitmask of the box they lie in, whichever
// is smaller: at most one bit per voxel of that box, per segment changed, and a few bytes for a
// stroke that flipped a few runs. Undo and redo flip the same voxels back and forth (a word-wise
// XOR over the box), so both cost the box's bits, not the volume's. Segments are named by the
// caller's ids (the window's segment list); the masks are the caller's.
//
// Use (the window's Edit > Undo): copy the mask before a stroke, let the stroke change it, then
// record(EditStep{"Paint", {{id, MaskDiff::between(before, mask)}}}); undo()/redo() hand the
// history a function that gives the mask of an id.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "segmentation/BitMask.h"

namespace clearview::seg {

class MaskDiff {
  public:
    // The voxels that differ between two masks on one grid (InputError for two grids).
    static MaskDiff between(const BitMask& before, const BitMask& after);
    // Flips those voxels of `mask` (the mask after: gives the one before; and back).
    void flip(BitMask& mask) const;

    bool empty() const { return changed_ == 0; }
    std::size_t changedVoxels() const { return changed_; }
    // Memory held: the runs or the box's bits.
    std::size_t bytes() const {
        return runs_.size() * sizeof(uint32_t) + bits_.size() * sizeof(uint64_t);
    }
    // Voxels of the box the changes lie in (its rows' words, 64 voxels each).
    std::size_t boxVoxels() const;
    bool heldAsRuns() const { return !runs_.empty(); }

  private:
    std::array<int, 3> dims_{};
    // The changes' box: rows j0..j1 of slices k0..k1, words w0..w1 of each row.
    int j0_ = 0, j1_ = -1, k0_ = 0, k1_ = -1, w0_ = 0, w1_ = -1;
    std::size_t changed_ = 0;
    std::vector<uint32_t> runs_;  // (start, length) pairs of bit indices within the box
    std::vector<uint64_t> bits_;  // else the XOR of the box's words, row by row
};

struct EditStep {
    std::string what;  // "Paint", "Threshold", ... for Edit > Undo <what>
    std::vector<std::pair<int, MaskDiff>> changes;  // per segment id
    std::size_t bytes() const;
};

class EditHistory {
  public:
    // Steps beyond `budgetBytes` (all of them together) are forgotten, the oldest first; the
    // newest step is always kept.
    explicit EditHistory(std::size_t budgetBytes = std::size_t(512) << 20) : budget_(budgetBytes) {}

    // A new step (the redo steps are dropped). A step that changed nothing is not kept.
    void record(EditStep step);
    bool canUndo() const { return done_ > 0; }
    bool canRedo() const { return done_ < steps_.size(); }
    // What the next undo or redo reverts or repeats ("" when none).
    std::string undoText() const { return canUndo() ? steps_[done_ - 1].what : std::string(); }
    std::string redoText() const { return canRedo() ? steps_[done_].what : std::string(); }

    // Reverts (repeats) the last (next) step on the masks `maskOf` gives for its ids; returns the
    // ids changed (empty when there is nothing to undo or redo).
    std::vector<int> undo(const std::function<BitMask&(int)>& maskOf);
    std::vector<int> redo(const std::function<BitMask&(int)>& maskOf);

    std::size_t steps() const { return steps_.size(); }
    std::size_t bytes() const;
    void clear() {
        steps_.clear();
        done_ = 0;
    }
    // Drops segment `id`'s changes from every step (the segment was deleted); the other
    // segments' changes stay undoable.
    void forget(int id);

  private:
    std::vector<EditStep> steps_;
    std::size_t done_ = 0;  // steps_[0, done_) are applied
    std::size_t budget_;
};

}  // namespace clearview::seg
