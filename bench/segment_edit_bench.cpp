// The Segment Editor's core on a 512x512x600 CT (the head phantom resampled along z, made at
// benchmark time: bench/BenchVolume.h), on every core (segmentation/SegmentEditing.h):
//  - a threshold preview change: the threshold mask recomputed into the preview's memory, as the
//    window does on each move of the slider (several ranges, median; target 200 ms);
//  - grow from one seed: threshold and the part connected to a seed in the skull, from scratch
//    (target 2 s);
//  - undo (and redo) of a brush stroke and of a threshold applied to the whole volume (target
//    100 ms), and the memory each undo step holds, in bits per voxel of the volume (target <= 1);
//  - for the record: islands, a 2 mm margin, fill holes, scissors across the head, one brush dab.
// JSON on stdout and in OUT.json.
//   clearview-segment-edit-bench [OUT.json]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "BenchVolume.h"
#include "core/Parallel.h"
#include "segmentation/EditHistory.h"
#include "segmentation/SegmentEditing.h"

namespace {

using Clock = std::chrono::steady_clock;
using clearview::bench::median;
namespace seg = clearview::seg;

double timeMs(const std::function<void()>& f) {
    const auto t0 = Clock::now();
    f();
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::vector<double> repeat(int n, const std::function<void(int)>& f) {
    std::vector<double> ms;
    for (int i = 0; i < n; ++i)
        ms.push_back(timeMs([&] { f(i); }));
    return ms;
}

}  // namespace

int main(int argc, char** argv) {
    const std::string out = argc > 1 ? argv[1] : "";
    nlohmann::ordered_json r;
    const auto t0 = Clock::now();
    const clearview::Volume ct = clearview::bench::makeTallVolume(CLEARVIEW_SHARED_DATA, 600);
    const clearview::Grid& g = ct.grid;
    r["grid"] = {g.dims[0], g.dims[1], g.dims[2]};
    r["spacing_mm"] = {g.spacing.x, g.spacing.y, g.spacing.z};
    r["voxels"] = g.voxelCount();
    r["threads"] = clearview::workerThreads();
    r["volume_made_ms"] = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

    // Threshold preview: the slider's ranges one after another, into one mask.
    const std::vector<seg::ValueRange> ranges = {{300, 3000}, {250, 3000},  {200, 3000},
                                                 {150, 3000}, {-500, 3000}, {-200, 200},
                                                 {400, 3000}, {350, 2000}};
    seg::BitMask preview(g);
    seg::thresholdInto(ct, ranges[0], preview);  // its memory touched once, as the window's is
    const std::vector<double> previewMs = repeat(int(ranges.size()) * 2, [&](int i) {
        seg::thresholdInto(ct, ranges[std::size_t(i) % ranges.size()], preview);
    });
    r["threshold_preview_ms"] = median(previewMs);
    r["threshold_preview_max_ms"] = *std::max_element(previewMs.begin(), previewMs.end());
    r["mask_bytes"] = preview.bytes();

    // A seed in the skull: the first voxel of the largest island of bone (found untimed).
    const seg::ValueRange bone{300, 3000};
    const std::vector<seg::Island> bones = seg::islands(seg::threshold(ct, bone));
    const std::array<int, 3> seed = bones.front().firstVoxel;
    r["bone_islands"] = bones.size();
    seg::BitMask grown;
    const std::vector<double> growMs =
        repeat(3, [&](int) { grown = seg::keepConnected(seg::threshold(ct, bone), seed); });
    r["grow_from_seed_ms"] = median(growMs);
    r["grown_voxels"] = grown.count();
    r["threshold_voxels"] = seg::threshold(ct, bone).count();

    // Undo and redo: a brush stroke (a drag of 40 dabs of 6 mm across the skull) and a threshold
    // applied over the whole volume.
    seg::EditHistory history;
    seg::BitMask mask = grown;
    auto maskOf = [&](int) -> seg::BitMask& { return mask; };
    const clearview::Vec3 from = g.indexToLps({120, 256, 300}), to = g.indexToLps({400, 256, 300});
    seg::BitMask before = mask;
    const double strokeMs = timeMs([&] {
        for (int d = 0; d < 40; ++d)
            seg::paintBrush(mask, {from + (to - from) * (d / 39.0), 6, std::nullopt}, false);
    });
    double diffMs = 0;
    {
        seg::MaskDiff diff;
        diffMs = timeMs([&] { diff = seg::MaskDiff::between(before, mask); });
        r["stroke"] = {
            {"dabs", 40},
            {"paint_ms", strokeMs},
            {"diff_ms", diffMs},
            {"changed_voxels", diff.changedVoxels()},
            {"undo_bytes", diff.bytes()},
            {"held_as", diff.heldAsRuns() ? "runs" : "bitmask"},
            {"bits_per_voxel_of_volume", 8.0 * double(diff.bytes()) / double(g.voxelCount())}};
        history.record({"Paint", {{1, std::move(diff)}}});
    }
    before = mask;
    seg::thresholdInto(ct, {-500, 3000}, mask);
    {
        seg::MaskDiff diff;
        diffMs = timeMs([&] { diff = seg::MaskDiff::between(before, mask); });
        r["threshold_step"] = {
            {"diff_ms", diffMs},
            {"changed_voxels", diff.changedVoxels()},
            {"box_voxels", diff.boxVoxels()},
            {"undo_bytes", diff.bytes()},
            {"held_as", diff.heldAsRuns() ? "runs" : "bitmask"},
            {"bits_per_voxel_of_volume", 8.0 * double(diff.bytes()) / double(g.voxelCount())}};
        history.record({"Threshold", {{1, std::move(diff)}}});
    }
    const seg::BitMask after = mask;
    std::vector<double> undoBig, redoBig, undoStroke, redoStroke;
    bool restored = true;
    for (int i = 0; i < 5; ++i) {
        undoBig.push_back(timeMs([&] { history.undo(maskOf); }));
        restored = restored && mask == before;
        undoStroke.push_back(timeMs([&] { history.undo(maskOf); }));
        restored = restored && mask == grown;
        redoStroke.push_back(timeMs([&] { history.redo(maskOf); }));
        redoBig.push_back(timeMs([&] { history.redo(maskOf); }));
        restored = restored && mask == after;
    }
    r["undo_threshold_ms"] = median(undoBig);
    r["redo_threshold_ms"] = median(redoBig);
    r["undo_stroke_ms"] = median(undoStroke);
    r["redo_stroke_ms"] = median(redoStroke);
    r["undo_restores_exactly"] = restored;
    r["history_bytes"] = history.bytes();
    r["history_bits_per_voxel_per_step"] =
        8.0 * double(history.bytes()) / double(g.voxelCount()) / double(history.steps());

    // For the record.
    r["islands_largest_ms"] = median(repeat(3, [&](int) { (void)seg::keepLargestIsland(grown); }));
    r["margin_2mm_ms"] = median(repeat(3, [&](int) { (void)seg::margin(grown, 2); }));
    r["margin_minus_2mm_ms"] = median(repeat(3, [&](int) { (void)seg::margin(grown, -2); }));
    r["fill_holes_ms"] = median(repeat(3, [&](int) { (void)seg::fillHoles(grown); }));
    const clearview::Vec3 c = g.centerLps(), n = g.direction.column(1), u = g.direction.column(0),
                          w = g.direction.column(2);
    const seg::ScissorsShape cut{
        {c - u * 60 - w * 80, c + u * 60 - w * 80, c + u * 10 + w * 90}, n, std::nullopt};
    r["scissors_ms"] = median(repeat(3, [&](int) { (void)seg::scissorsRegion(g, cut); }));
    seg::BitMask dab = grown;
    r["brush_dab_ms"] = median(repeat(9, [&](int i) {
        seg::paintBrush(dab, {c + u * double(i), 5, std::nullopt}, false);
    }));

    const std::string text = r.dump(2);
    std::cout << text << "\n";
    if (!out.empty())
        std::ofstream(out) << text << "\n";
    return restored ? 0 : 1;
}
