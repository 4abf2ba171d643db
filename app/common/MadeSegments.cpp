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
#include "app/common/SettingsRanges.h"
#include "io/VolumeReaders.h"
#include "io/data/Error.h"
#include "segmentation/LabelOps.h"

namespace cv::app {

namespace {

std::optional<double> numberIn(const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
        return std::nullopt;
    return v;
}

const char* kRules =
    "threshold=LO..HI, seed=X,Y,Z, islands=seeded|largest|all|Vml, margin=MM, fill-holes, "
    "plus=SEGMENT, minus=SEGMENT, within=SEGMENT, hollow=MM, median=MM, opening=MM, closing=MM "
    "or color=#rrggbb";

SegmentRule parseRule(const std::string& recipe, const std::string& text) {
    auto bad = [&](const std::string& why) {
        return UsageError("--segment-add " + recipe + ": rule \"" + text + "\" " + why);
    };
    const auto eq = text.find('=');
    const std::string key = text.substr(0, eq);
    const std::string value = eq == std::string::npos ? std::string() : text.substr(eq + 1);
    SegmentRule r;
    r.text = text;
    auto mm = [&](bool positive) {
        const std::optional<double> v = numberIn(value);
        if (!v || std::abs(*v) > 1000 || (positive && !(*v > 0)))
            throw bad(positive ? "needs millimetres, more than 0 and at most 1000"
                               : "needs millimetres from -1000 to 1000");
        return *v;
    };
    if (key == "threshold") {
        r.kind = SegmentRule::Kind::Threshold;
        const auto dots = value.find("..");
        const std::optional<double> lo =
            dots == std::string::npos ? std::nullopt : numberIn(value.substr(0, dots));
        const std::optional<double> hi =
            dots == std::string::npos ? std::nullopt : numberIn(value.substr(dots + 2));
        if (!lo || !hi)
            throw bad(
                "needs LO..HI, two numbers (HU, or the volume's own values), e.g. "
                "threshold=150..600");
        if (*lo > *hi)
            throw bad("has LO above HI");
        r.range = {*lo, *hi};
    } else if (key == "seed") {
        r.kind = SegmentRule::Kind::Seed;
        std::vector<double> c;
        std::stringstream ss(value);
        for (std::string part; std::getline(ss, part, ',');)
            if (const auto v = numberIn(part))
                c.push_back(*v);
            else
                c.push_back(std::numeric_limits<double>::quiet_NaN());
        if (c.size() != 3 ||
            !std::all_of(c.begin(), c.end(), [](double x) { return std::isfinite(x); }))
            throw bad("needs X,Y,Z, a point in LPS mm, e.g. seed=2,-20,-110");
        r.lps = {c[0], c[1], c[2]};
    } else if (key == "islands") {
        r.kind = SegmentRule::Kind::Islands;
        if (value == "seeded") {
            r.keep = SegmentRule::Keep::Seeded;
        } else if (value == "largest") {
            r.keep = SegmentRule::Keep::Largest;
        } else if (value == "all") {
            r.keep = SegmentRule::Keep::All;
        } else {
            const bool ml = value.size() > 2 && (value.substr(value.size() - 2) == "ml" ||
                                                 value.substr(value.size() - 2) == "mL");
            const std::optional<double> v =
                ml ? numberIn(value.substr(0, value.size() - 2)) : std::nullopt;
            if (!v || *v < 0)
                throw bad(
                    "needs seeded, largest, all or a volume in mL (islands=0.5ml: those "
                    "of 0.5 mL and more)");
            r.keep = SegmentRule::Keep::AtLeast;
            r.number = *v;
        }
    } else if (key == "margin") {
        r.kind = SegmentRule::Kind::Margin;
        r.number = mm(false);
    } else if (key == "fill-holes" && eq == std::string::npos) {
        r.kind = SegmentRule::Kind::FillHoles;
    } else if (key == "plus" || key == "minus" || key == "within") {
        r.kind = key == "plus"    ? SegmentRule::Kind::Plus
                 : key == "minus" ? SegmentRule::Kind::Minus
                                  : SegmentRule::Kind::Within;
        if (value.empty())
            throw bad("needs a segment's name or label value");
        r.segment = value;
    } else if (key == "hollow" || key == "median" || key == "opening" || key == "closing") {
        r.kind = key == "hollow"    ? SegmentRule::Kind::Hollow
                 : key == "median"  ? SegmentRule::Kind::Median
                 : key == "opening" ? SegmentRule::Kind::Opening
                                    : SegmentRule::Kind::Closing;
        r.number = mm(true);
    } else if (key == "color") {
        r.kind = SegmentRule::Kind::Color;
        if (value.size() != 7 || value[0] != '#' ||
            value.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
            throw bad("needs #rrggbb");
        for (int c = 0; c < 3; ++c)
            r.color[std::size_t(c)] =
                uint8_t(std::strtol(value.substr(std::size_t(1 + 2 * c), 2).c_str(), nullptr, 16));
    } else {
        throw bad(std::string("is not one of ") + kRules);
    }
    return r;
}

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

void checkSegmentName(const std::string& name) {
    const std::string what = "--segment-add: the name \"" + name + "\" ";
    if (name.empty())
        throw UsageError("--segment-add: a new segment needs a name (NAME:RULE[:RULE...])");
    if (name.size() > 64)
        throw UsageError(what + "is longer than 64 characters");
    if (name.find_first_of(":,+=") != std::string::npos)
        throw UsageError(what + "holds one of : , + = (they separate rules and layers)");
    if (std::any_of(name.begin(), name.end(),
                    [](unsigned char c) { return c < 0x20 || c == 0x7f; }))
        throw UsageError(what + "holds control characters");
    if (name.find_first_not_of("0123456789") == std::string::npos)
        throw UsageError(what + "is a number, which segment:N reads as a label value");
    if (name.find_first_not_of(' ') == std::string::npos)
        throw UsageError(what + "is blank");
}

SegmentRecipe parseSegmentRecipe(const std::string& text) {
    SegmentRecipe r;
    r.text = text;
    const auto colon = text.find(':');
    r.name = text.substr(0, colon);
    if (colon == std::string::npos || colon + 1 == text.size())
        throw UsageError("--segment-add " + text +
                         ": expected NAME:RULE[:RULE...], e.g. "
                         "aorta:threshold=150..600:seed=2,-20,-110:islands=seeded");
    checkSegmentName(r.name);
    std::stringstream ss(text.substr(colon + 1));
    bool started = false, seeded = false;
    for (std::string part; std::getline(ss, part, ':');) {
        if (part.empty())
            throw UsageError("--segment-add " + text + ": an empty rule (two ':' in a row)");
        SegmentRule rule = parseRule(text, part);
        using K = SegmentRule::Kind;
        if ((rule.kind == K::Seed || rule.kind == K::Islands) && !started)
            throw UsageError("--segment-add " + text + ": rule \"" + part +
                             "\" needs a segment to work on: give threshold=LO..HI or "
                             "plus=SEGMENT before it");
        if (rule.kind == K::Islands && rule.keep == SegmentRule::Keep::Seeded && !seeded)
            throw UsageError("--segment-add " + text + ": rule \"" + part +
                             "\" keeps the island of a seed: give seed=X,Y,Z before it");
        started = started || rule.kind == K::Threshold || rule.kind == K::Plus;
        seeded = seeded || rule.kind == K::Seed;
        if (rule.kind == K::Color)
            r.color = rule.color;
        r.rules.push_back(rule);
    }
    if (std::none_of(r.rules.begin(), r.rules.end(), [](const SegmentRule& x) {
            return x.kind == SegmentRule::Kind::Threshold || x.kind == SegmentRule::Kind::Plus;
        }))
        throw UsageError("--segment-add " + text +
                         ": the rules make no voxel: give threshold=LO..HI or plus=SEGMENT");
    return r;
}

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

}  // namespace cv::app
