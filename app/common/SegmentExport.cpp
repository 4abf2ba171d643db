#include "app/common/SegmentExport.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>

#include "app/common/Resources.h"
#include "app/common/SegmentColors.h"
#include "app/common/SegmentSidecar.h"
#include "core/Error.h"
#include "segmentation/LabelOps.h"

namespace clearview::app {

namespace {

// The codes table by structure name (resources/segment-colors/anatomy-codes.tsv).
const std::map<std::string, SegmentCodes>& codesTable() {
    static const std::map<std::string, SegmentCodes> t = [] {
        std::map<std::string, SegmentCodes> out;
        const embedded::File* f = embedded::appResources().find("segment-colors/anatomy-codes.tsv");
        if (!f)
            return out;
        std::istringstream in{std::string(f->text())};
        for (std::string line; std::getline(in, line);) {
            if (line.empty() || line[0] == '#')
                continue;
            std::vector<std::string> cells;
            std::stringstream row(line);
            for (std::string cell; std::getline(row, cell, '\t');)
                cells.push_back(cell);
            cells.resize(10);
            SegmentCodes c;
            c.category = {cells[1], cells[2], cells[3]};
            c.type = {cells[4], cells[5], cells[6]};
            if (!cells[8].empty())
                c.modifier = io::CodedConcept{cells[7], cells[8], cells[9]};
            c.known = true;
            if (!cells[0].empty() && !c.category.value.empty() && !c.type.value.empty())
                out.emplace(cells[0], c);
        }
        return out;
    }();
    return t;
}

bool hasVoxels(const LabelMap& map, int value) {
    for (const std::vector<uint16_t>* l : {&map.labels})
        if (std::find(l->begin(), l->end(), uint16_t(value)) != l->end())
            return true;
    for (const std::vector<uint16_t>& l : map.moreLayers)
        if (std::find(l.begin(), l.end(), uint16_t(value)) != l.end())
            return true;
    return false;
}

}  // namespace

SegmentCodes segmentCodes(const std::string& name) {
    const auto& t = codesTable();
    for (const std::optional<std::string>& key :
         {anatomicalName(name), std::optional<std::string>(structureKey(name))})
        if (key)
            if (const auto it = t.find(*key); it != t.end())
                return it->second;
    SegmentCodes tissue;
    tissue.category = {"SCT", "85756007", "Tissue"};
    tissue.type = {"SCT", "85756007", "Tissue"};
    return tissue;
}

void saveStudySegments(const std::string& path, const Study& study) {
    if (!study.labels || study.labels->segments.empty())
        throw InputError(
            "--save-segments: the study has no segments (give --labels FILE or "
            "--segment-add)");
    writeSegNrrd(path, *study.labels);
}

std::string exportStudySegmentation(const std::string& path, const Study& study) {
    if (study.volume.study.files.empty())
        throw InputError(
            "--export-seg files the segments into the source study: the input must be a DICOM "
            "series");
    if (!study.labels || study.labels->segments.empty())
        throw InputError(
            "--export-seg: the study has no segments (give --labels FILE or "
            "--segment-add)");
    const LabelMap& map = *study.labels;
    std::vector<io::SegSegment> segments;
    const std::string labelFile = map.sourcePath.empty()
                                      ? std::string("a label map")
                                      : std::filesystem::path(map.sourcePath).filename().string();
    for (const Segment& s : map.segments) {
        if (!hasVoxels(map, s.value))
            continue;
        io::SegSegment out;
        out.value = s.value;
        out.label = s.name;
        out.color = s.color;
        const SegmentCodes codes = segmentCodes(s.name);
        out.category = codes.category;
        out.type = codes.type;
        out.typeModifier = codes.modifier;
        const auto made = std::find_if(study.made.begin(), study.made.end(),
                                       [&](const MadeSegment& m) { return m.value == s.value; });
        if (made == study.made.end()) {
            // Of a label map: made by whatever made the map (TotalSegmentator's, automatically).
            out.algorithm = io::SegmentAlgorithm::Automatic;
            out.algorithmName = "label map " + labelFile;
        } else if (made->recipe.empty()) {
            out.algorithm = io::SegmentAlgorithm::Manual;
            out.description = "made by hand in ClearView";
        } else {
            out.algorithm = io::SegmentAlgorithm::SemiAutomatic;
            out.algorithmName = "ClearView";
            out.description = made->recipe;
        }
        segments.push_back(out);
    }
    if (segments.empty())
        throw InputError("--export-seg: no segment of the study holds a voxel");
    return io::writeDicomSegmentation(path, map, segments, study.volume.study.files, {}, true);
}

}  // namespace clearview::app
