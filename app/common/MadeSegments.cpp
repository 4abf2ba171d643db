#include "app/common/MadeSegments.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>

#include "app/common/LayerData.h"
#include "app/common/SegmentColors.h"
#include "app/common/SegmentSidecar.h"
#include "app/common/SettingsSchema.h"
#include "core/Error.h"
#include "core/Text.h"
#include "io/VolumeReaders.h"
#include "segmentation/LabelOps.h"

namespace clearview::app {

namespace {

std::string unitOf(const Volume& v) {
    return showsHounsfield(v) ? " HU" : " (the volume's own values; they are not HU)";
}

// The volume's extent in LPS mm, for a seed that lies outside it.
std::string extentText(const Grid& g) {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (const Vec3& c : g.cornersLps())
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a]);
        }
    return "L " + formatNumber(lo.x) + " to " + formatNumber(hi.x) + ", P " + formatNumber(lo.y) +
           " to " + formatNumber(hi.y) + ", S " + formatNumber(lo.z) + " to " + formatNumber(hi.z) +
           " mm";
}

// The layers of a label map, first one first.
std::vector<std::vector<uint16_t>*> layersOf(LabelMap& map) {
    std::vector<std::vector<uint16_t>*> out{&map.labels};
    for (std::vector<uint16_t>& l : map.moreLayers)
        out.push_back(&l);
    return out;
}

// Puts `value` into the first layer where it overlaps no other segment (a new layer if none).
void placeInMap(LabelMap& map, const seg::BitMask& mask, int value) {
    for (std::vector<uint16_t>* layer : layersOf(map))
        std::replace(layer->begin(), layer->end(), uint16_t(value), uint16_t(0));
    for (std::vector<uint16_t>* layer : layersOf(map))
        if (!seg::overlapsLabels(mask, *layer)) {
            seg::writeLabel(mask, uint16_t(value), *layer);
            return;
        }
    map.moreLayers.emplace_back(map.grid.voxelCount(), 0);
    seg::writeLabel(mask, uint16_t(value), map.moreLayers.back());
}

void addToTable(LabelMap& map, const Segment& s) {
    map.segments.erase(std::remove_if(map.segments.begin(), map.segments.end(),
                                      [&](const Segment& x) { return x.value == s.value; }),
                       map.segments.end());
    map.segments.push_back(s);
    std::sort(map.segments.begin(), map.segments.end(),
              [](const Segment& a, const Segment& b) { return a.value < b.value; });
}

bool sameGridAsVolume(const Study& study, const LabelMap& map) {
    return map.grid.sameAs(study.volume.grid) &&
           map.labels.size() == study.volume.grid.voxelCount();
}

// The planes of a gap without data hold no segment (docs/RENDERING.md, "No data").
void clearNoData(seg::BitMask& mask, const Volume& volume) {
    for (const SliceGap& gap : volume.gaps) {
        if (gap.filled)
            continue;
        for (int k = std::max(gap.firstPlane, 0); k <= gap.lastPlane && k < mask.dims()[2]; ++k)
            for (int j = 0; j < mask.dims()[1]; ++j)
                std::fill(mask.row(j, k), mask.row(j, k) + mask.wordsPerRow(), 0);
    }
}

}  // namespace

seg::BitMask studySegmentMask(const Study& study, int value) {
    if (!study.labels)
        throw InputError("the study has no segments (give --labels FILE or --segment-add)");
    return seg::maskOfLabels(*study.labels, {value});
}

seg::BitMask studySegmentMask(const Study& study, const std::string& names) {
    if (!study.labels)
        throw InputError("no segment \"" + names +
                         "\": the study has no segments (give --labels FILE or --segment-add)");
    // "liver+spleen": the segments together, as segment:NAME+NAME names them.
    std::vector<int> values;
    std::stringstream parts(names);
    for (std::string part; std::getline(parts, part, '+');)
        values.push_back(findSegment(*study.labels, part));
    return seg::maskOfLabels(*study.labels, values);
}

seg::BitMask makeSegmentMask(const Study& study, const SegmentRecipe& recipe) {
    const Volume& v = study.volume;
    const Grid& g = v.grid;
    seg::BitMask mask(g);
    bool started = false;
    // The seeds of the last run of seed rules: grown from together.
    std::vector<std::array<int, 3>> seeds;
    bool seedRun = false;
    seg::BitMask beforeSeeds;
    const SegmentRule* lastThreshold = nullptr;
    auto fail = [&](const SegmentRule& rule, const std::string& why) {
        return InputError("--segment-add " + recipe.text + ": " + rule.text + " " + why);
    };
    for (const SegmentRule& rule : recipe.rules) {
        using K = SegmentRule::Kind;
        try {
            switch (rule.kind) {
                case K::Threshold:
                    if (!started) {
                        seg::thresholdInto(v, rule.range, mask);
                    } else {
                        seg::intersect(mask, seg::threshold(v, rule.range));
                    }
                    lastThreshold = &rule;
                    break;
                case K::Seed: {
                    const auto voxel = seg::voxelAt(g, rule.lps);
                    if (!voxel)
                        throw fail(rule, "lies outside the volume (" + extentText(g) + ")");
                    if (!seedRun) {
                        beforeSeeds = mask;
                        seeds.clear();
                    }
                    if (!beforeSeeds.get((*voxel)[0], (*voxel)[1], (*voxel)[2])) {
                        const int value = v.at((*voxel)[0], (*voxel)[1], (*voxel)[2]);
                        if (lastThreshold && !lastThreshold->range.contains(value))
                            throw fail(rule, "lies at " + std::to_string(value) + unitOf(v) +
                                                 ", outside " + lastThreshold->text);
                        throw fail(rule, "lies at " + std::to_string(value) + unitOf(v) +
                                             ", outside the segment the rules before it make");
                    }
                    seeds.push_back(*voxel);
                    mask = seg::keepConnected(beforeSeeds, seeds);
                    break;
                }
                case K::Islands:
                    switch (rule.keep) {
                        case SegmentRule::Keep::Seeded: {
                            std::vector<std::array<int, 3>> in;
                            for (const auto& x : seeds)
                                if (mask.get(x[0], x[1], x[2]))
                                    in.push_back(x);
                            if (in.empty())
                                throw fail(rule,
                                           "finds no seed within the segment the rules "
                                           "before it leave");
                            mask = seg::keepConnected(mask, in);
                            break;
                        }
                        case SegmentRule::Keep::Largest:
                            mask = seg::keepLargestIsland(mask);
                            break;
                        case SegmentRule::Keep::All:
                            break;
                        case SegmentRule::Keep::AtLeast:
                            mask = seg::removeSmallIslands(mask, rule.number);
                            break;
                    }
                    break;
                case K::Margin:
                    mask = seg::margin(mask, rule.number);
                    break;
                case K::FillHoles:
                    mask = seg::fillHoles(mask);
                    break;
                case K::Plus:
                    seg::unite(mask, studySegmentMask(study, rule.segment));
                    break;
                case K::Minus:
                    seg::subtract(mask, studySegmentMask(study, rule.segment));
                    break;
                case K::Within:
                    seg::intersect(mask, studySegmentMask(study, rule.segment));
                    break;
                case K::Hollow:
                    mask = seg::hollow(mask, rule.number);
                    break;
                case K::Median:
                    mask = seg::smooth(mask, seg::Smoothing::Median, rule.number);
                    break;
                case K::Opening:
                    mask = seg::smooth(mask, seg::Smoothing::Opening, rule.number);
                    break;
                case K::Closing:
                    mask = seg::smooth(mask, seg::Smoothing::Closing, rule.number);
                    break;
                case K::Color:
                    continue;
            }
        } catch (const InputError& e) {
            const std::string what = e.what();
            if (what.rfind("--segment-add ", 0) == 0)
                throw;
            throw InputError("--segment-add " + recipe.text + ": " + rule.text + ": " + what);
        }
        started = started || rule.kind == K::Threshold || rule.kind == K::Plus;
        seedRun = rule.kind == K::Seed;
        if (!mask.any()) {
            std::string why = "leaves no voxel";
            if (rule.kind == K::Threshold)
                why += " (the volume's values lie from " +
                       std::to_string(*std::min_element(v.voxels.begin(), v.voxels.end())) +
                       " to " +
                       std::to_string(*std::max_element(v.voxels.begin(), v.voxels.end())) +
                       unitOf(v) + ")";
            throw fail(rule, why);
        }
    }
    clearNoData(mask, v);
    if (!mask.any())
        throw InputError("--segment-add " + recipe.text +
                         ": every voxel it makes lies where the volume has no data (no slices)");
    return mask;
}

int addMadeSegment(Study& study, const std::string& name, const seg::BitMask& mask,
                   const std::string& recipe, const std::optional<std::array<uint8_t, 3>>& color) {
    const std::string what =
        recipe.empty() ? "segment \"" + name + "\"" : "--segment-add " + recipe;
    if (mask.dims() != study.volume.grid.dims)
        throw InputError(what + ": the segment lies on another grid than the volume");
    if (!mask.any())
        throw InputError(what + ": the segment holds no voxel");
    if (!study.labels) {
        LabelMap map;
        map.grid = study.volume.grid;
        map.labels.assign(map.grid.voxelCount(), 0);
        map.sourcePath = "the study's segments";
        study.labels = std::move(map);
    }
    for (const LabelMap* map :
         {&*study.labels, study.labelsAsStored ? &*study.labelsAsStored : nullptr}) {
        if (!map)
            continue;
        try {
            findSegment(*map, name);
        } catch (const InputError&) {
            continue;  // no such segment yet
        }
        throw InputError(what + ": the study has a segment named \"" + name +
                         "\" already; choose another name");
    }
    int value = 0;
    for (const LabelMap* map :
         {&*study.labels, study.labelsAsStored ? &*study.labelsAsStored : nullptr})
        if (map)
            for (const Segment& s : map->segments)
                value = std::max(value, s.value);
    if (++value > 65535)
        throw InputError(what + ": the study has no label value left for another segment");
    Segment s;
    s.value = value;
    s.name = name;
    if (color) {
        s.color = *color;
        s.colorGiven = true;
    } else {
        s.color = anatomicalColor(name).value_or(labelColor(value));
    }
    placeInMap(*study.labels, mask, value);
    addToTable(*study.labels, s);
    if (study.labelsAsStored && sameGridAsVolume(study, *study.labelsAsStored)) {
        placeInMap(*study.labelsAsStored, mask, value);
        addToTable(*study.labelsAsStored, s);
    }
    study.made.push_back({value, recipe});
    return value;
}

void setMadeSegmentVoxels(Study& study, int value, const seg::BitMask& mask) {
    const auto it = std::find_if(study.made.begin(), study.made.end(),
                                 [value](const MadeSegment& m) { return m.value == value; });
    if (it == study.made.end() || !study.labels)
        throw InputError("label " + std::to_string(value) + " is no segment made in ClearView");
    if (mask.dims() != study.volume.grid.dims)
        throw InputError("the segment lies on another grid than the volume");
    placeInMap(*study.labels, mask, value);
    if (study.labelsAsStored && study.labelsAsStored->find(value))
        placeInMap(*study.labelsAsStored, mask, value);
    it->recipe.clear();
}

void applyMadeSegments(Study& study, const StudyRequest& request) {
    if (!request.madeSegmentsFile.empty()) {
        const std::string& file = request.madeSegmentsFile;
        LabelMap kept = io::readLabelMap(file);
        if (!kept.grid.sameAs(study.volume.grid)) {
            if (seg::overlapVoxels(kept, study.volume.grid) == 0)
                throw InputError(file + ": the made segments do not overlap the volume");
            kept = seg::resampleNearest(kept, study.volume.grid);
            study.notices.push_back(file + ": made segments resampled onto the volume's grid");
        }
        for (const Segment& s : kept.segments) {
            const seg::BitMask mask = seg::maskOfLabels(kept, {s.value});
            if (!mask.any())
                continue;
            addMadeSegment(study, s.name, mask, "",
                           s.colorGiven ? std::optional(s.color) : std::nullopt);
        }
    }
    for (const std::string& text : request.segmentRecipes) {
        SegmentRecipe recipe;
        try {
            recipe = parseSegmentRecipe(text);
        } catch (const UsageError& e) {
            throw InputError(e.what());
        }
        const seg::BitMask mask = makeSegmentMask(study, recipe);
        const int value = addMadeSegment(study, recipe.name, mask, text, recipe.color);
        const seg::MaskStats stats = seg::maskStats(mask);
        study.notices.push_back("segment \"" + recipe.name + "\" made (label " +
                                std::to_string(value) + "): " + std::to_string(stats.voxels) +
                                " voxels, " + formatNumber(stats.volumeMl) + " mL");
    }
}

std::string madeSegmentsFileFor(const std::string& sessionPath) {
    std::filesystem::path p(sessionPath);
    const std::string stem = p.extension() == ".json" ? p.stem().string() : p.filename().string();
    return (p.parent_path() / (stem + ".segments.seg.nrrd")).string();
}

void writeMadeSegments(const std::string& path, const Study& study) {
    if (study.made.empty() || !study.labels)
        throw InputError("the study has no segments made in ClearView to keep");
    LabelMap map;
    map.grid = study.volume.grid;
    map.labels.assign(map.grid.voxelCount(), 0);
    for (const MadeSegment& m : study.made) {
        const Segment* s = study.labels->find(m.value);
        if (!s)
            continue;
        placeInMap(map, studySegmentMask(study, m.value), m.value);
        addToTable(map, *s);
    }
    writeSegNrrd(path, map);
}

}  // namespace clearview::app
