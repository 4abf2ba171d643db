#include "segmentation/ValueScale.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

namespace clearview::seg {

namespace {

// Every voxel, or a sample of at most kMaxSamples at a stride that is no multiple of a row or a
// plane: the landmarks of 4 M samples stay within a value of the whole volume's.
constexpr std::size_t kMaxSamples = std::size_t(1) << 22;

struct Histogram {
    std::vector<double> counts;  // by value - min
    double total = 0;
    int min = 0, max = 0;

    double at(int value) const {
        return value < min || value > max ? 0.0 : counts[std::size_t(value - min)];
    }
    // The smallest value at or below which `fraction` of the samples lie.
    int percentile(double fraction) const {
        double seen = 0;
        for (int v = min; v <= max; ++v) {
            seen += at(v);
            if (seen >= fraction * total)
                return v;
        }
        return max;
    }
};

Histogram histogramOf(const std::vector<int16_t>& voxels) {
    std::size_t stride = std::max<std::size_t>(1, voxels.size() / kMaxSamples);
    if (stride > 1 && stride % 2 == 0)
        ++stride;  // odd: no multiple of the even row lengths of CT matrices
    Histogram h;
    const auto [lo, hi] = std::minmax_element(voxels.begin(), voxels.end());
    h.min = *lo;
    h.max = *hi;
    h.counts.assign(std::size_t(h.max - h.min + 1), 0.0);
    for (std::size_t i = 0; i < voxels.size(); i += stride) {
        h.counts[std::size_t(voxels[i] - h.min)] += 1;
        h.total += 1;
    }
    return h;
}

struct Peak {
    int value = 0;
    double mass = 0;  // samples within the smoothing window about it
};

// The local maxima of the histogram smoothed over +-w values, over (from, to), each the highest
// within +-2w, holding at least 0.5 % of `samples` within +-w.
std::vector<Peak> peaksOf(const Histogram& h, int w, int from, int to, double samples) {
    std::vector<double> smooth(std::size_t(h.max - h.min + 1), 0.0);
    for (int v = h.min; v <= h.max; ++v) {
        double sum = 0;
        for (int d = -w; d <= w; ++d)
            sum += h.at(v + d);
        smooth[std::size_t(v - h.min)] = sum;
    }
    auto s = [&](int v) { return v < h.min || v > h.max ? 0.0 : smooth[std::size_t(v - h.min)]; };
    std::vector<Peak> peaks;
    for (int v = std::max(from + 1, h.min); v < std::min(to, h.max + 1); ++v) {
        bool highest = s(v) > 0;
        for (int d = -2 * w; d <= 2 * w && highest; ++d)
            highest = d == 0 || s(v + d) < s(v) || (s(v + d) == s(v) && d > 0);
        if (highest && s(v) >= 0.005 * samples)
            peaks.push_back({v, s(v)});
    }
    return peaks;
}

// Whether the end value `at` holds more than 0.5 % of `samples` and ten times its three
// neighbours together: values clipped to it (a window's floor or ceiling).
bool clippedAt(const Histogram& h, int at, int inward, double samples) {
    const double neighbours = h.at(at + inward) + h.at(at + 2 * inward) + h.at(at + 3 * inward);
    return h.at(at) > 0.005 * samples && h.at(at) > 10 * neighbours;
}

// Whether the voxels at `floor` lie only about the slices' edges, none near their centres: the
// padding outside a scanner's circular field of view, not air (air lies in the lungs, the bowel
// and about a body that does not fill the field). Looked at over the central disc of radius a
// third of the slice, every fourth voxel of every fourth slice.
bool floorIsPadding(const Volume& volume, int16_t floor) {
    const Grid& g = volume.grid;
    const double cx = 0.5 * (g.dims[0] - 1), cy = 0.5 * (g.dims[1] - 1);
    const double r = std::min(g.dims[0], g.dims[1]) / 3.0;
    std::size_t inDisc = 0, atFloor = 0;
    for (int k = 0; k < g.dims[2]; k += 4)
        for (int j = 0; j < g.dims[1]; j += 4)
            for (int i = 0; i < g.dims[0]; i += 4)
                if ((i - cx) * (i - cx) + (j - cy) * (j - cy) <= r * r) {
                    ++inDisc;
                    atFloor += volume.at(i, j, k) == floor;
                }
    return inDisc > 0 && double(atFloor) < 0.001 * double(inDisc);
}

std::string value(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
}

}  // namespace

ValueScale fitValueScale(const Volume& volume) {
    ValueScale scale;
    const std::string& modality = volume.study.modality;
    const bool ctLike = modality.empty() || modality == "CT";
    if (volume.voxels.empty())
        return scale;
    const Histogram h = histogramOf(volume.voxels);
    double air = 0;
    for (int v = h.min; v <= std::min(h.max, -800); ++v)
        air += h.at(v);
    if (ctLike && !(air < 0.0005 * h.total && h.min >= -200))
        return scale;
    scale.hounsfield = false;
    // A floor (air, and often lung and fat, clipped to the lowest value: a window) holds more than
    // 5 % of the voxels; a ceiling (bone clipped to the highest) is left out of the peaks.
    const bool clipped = clippedAt(h, h.min, 1, double(h.total)) && h.at(h.min) > 0.05 * h.total;
    const bool padding = clipped && floorIsPadding(volume, int16_t(h.min));
    const bool floor = clipped && !padding;
    // Padding outside the field of view is no value of the patient: left out like a floor (and a
    // ceiling is weighed against the voxels above the floor: a body in much air has few at it).
    const double samples = clipped ? h.total - h.at(h.min) : h.total;
    const bool ceiling = clippedAt(h, h.max, -1, samples);
    const int top = ceiling ? h.max : h.percentile(0.995);
    const int w = std::max(1, int(std::lround(0.01 * (top - h.min))));
    std::vector<Peak> peaks = peaksOf(h, w, clipped ? h.min + (padding ? 2 * w : 0) : h.min - 1,
                                      top - (ceiling ? 2 * w : 0), samples);
    if (!floor && peaks.empty()) {  // nothing to fit: the range itself
        scale.airValue = h.min;
        scale.tissueValue = std::max(top, h.min + 1);
    } else {
        scale.airValue = floor ? h.min : peaks.front().value;
        std::erase_if(peaks, [&](const Peak& p) { return p.value <= scale.airValue + 2 * w; });
        const Peak* heaviest = nullptr;
        for (const Peak& p : peaks)
            heaviest = !heaviest || p.mass > heaviest->mass ? &p : heaviest;
        // Soft tissue: the highest peak of some weight (bone has a tail, not a peak) not far above
        // the heaviest: fat (-100 HU) and soft tissue (40 HU) lie 16 % of the way from air to fat
        // apart, contrast-filled blood and dense bone far more.
        const Peak* tissue = nullptr;
        for (const Peak& p : peaks)
            if (p.mass >= 0.05 * heaviest->mass &&
                p.value <= heaviest->value + 0.3 * (heaviest->value - scale.airValue))
                tissue = &p;
        scale.tissueValue = tissue ? tissue->value : std::max(top, int(scale.airValue) + 1);
    }
    if (floor && ceiling && scale.tissueValue < top) {
        // A window clipped at both ends: its floor is no air (fat, lung and air lie there alike),
        // so the scale runs from soft tissue (40 HU) to the ceiling, taken as 1000 HU (dense
        // bone). The LIDC chest's ribs are whole from 40 to 65 and broken above 100; this puts
        // 200 HU at 60.
        scale.huPerValue = 960.0 / (top - scale.tissueValue);
        scale.huAtZero = 40 - scale.huPerValue * scale.tissueValue;
    } else {
        scale.huPerValue = 1040.0 / (scale.tissueValue - scale.airValue);
        scale.huAtZero = -1000 - scale.huPerValue * scale.airValue;
    }
    // The skin: midway from air to the first tissue above it (fat, where there is fat), as -500 HU
    // lies between air and fat. Above a real air peak that tissue lies at least halfway to soft
    // tissue (fat at -100 HU lies 87 % of the way; lung, noise about the body far lower); above a
    // floor the first peak is where the body begins.
    const Peak* first = nullptr;
    const double from =
        floor ? scale.airValue : scale.airValue + 0.5 * (scale.tissueValue - scale.airValue);
    for (const Peak& p : peaks)
        if (p.value > from && p.value <= scale.tissueValue && !first)
            first = &p;
    scale.skinValue = first ? 0.5 * (scale.airValue + first->value)
                            : std::max(scale.fromHu(-500), scale.airValue + 1.0);
    return scale;
}

std::string valueScaleNotice(const ValueScale& s) {
    return "values are not Hounsfield units (air at about " + value(s.airValue) + ", the skin at " +
           value(s.skinValue) + ", soft tissue at about " + value(s.tissueValue) +
           "): the default layers and table removal are fitted to them";
}

}  // namespace clearview::seg
