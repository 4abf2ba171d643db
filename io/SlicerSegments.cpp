#include "io/SlicerSegments.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "io/LabelValues.h"
#include "io/data/Error.h"

namespace cv::io {

namespace {

// A whole number from header text, -1 when it is none (atoi's overflow is undefined).
long wholeNumber(const std::string& text) {
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    return end != text.c_str() && v >= 0 && v <= 1000000 ? v : -1;
}

}  // namespace

std::vector<SlicerSegment> slicerSegments(const std::map<std::string, std::string>& kv,
                                          const std::string& path) {
    std::vector<SlicerSegment> out;
    for (int n = 0; n < 10000; ++n) {
        const std::string prefix = "Segment" + std::to_string(n) + "_";
        const auto name = kv.find(prefix + "Name");
        if (name == kv.end())
            break;
        SlicerSegment s;
        // Names reach the window, JSON and DICOM: well-formed UTF-8 without control characters.
        s.name = sanitizedUtf8(name->second.substr(0, 256));
        if (s.name.empty())
            s.name = "segment " + std::to_string(n + 1);
        const auto value = kv.find(prefix + "LabelValue");
        s.labelValue = value == kv.end() ? n + 1 : int(wholeNumber(value->second));
        if (s.labelValue < 1 || s.labelValue > 65535)
            throw InputError(path + ": segment \"" + s.name + "\" has label value " +
                             value->second + " (expected 1 to 65535)");
        if (const auto layer = kv.find(prefix + "Layer"); layer != kv.end())
            s.layer = int(wholeNumber(layer->second));
        if (const auto color = kv.find(prefix + "Color"); color != kv.end()) {
            std::istringstream in(color->second);
            double c[3];
            if (in >> c[0] >> c[1] >> c[2]) {
                std::array<uint8_t, 3> rgb{};
                for (int k = 0; k < 3; ++k)
                    rgb[std::size_t(k)] = uint8_t(std::lround(std::clamp(c[k], 0.0, 1.0) * 255));
                s.color = rgb;
            }
        }
        out.push_back(s);
    }
    return out;
}

void applySlicerSegments(LabelMap& m, const std::map<std::string, std::string>& kv,
                         const std::string& path) {
    for (const SlicerSegment& d : slicerSegments(kv, path)) {
        if (d.layer != 0)
            throw InputError(path + ": segment \"" + d.name + "\" lies in layer " +
                             std::to_string(d.layer) + " but the file holds one layer");
        for (Segment& s : m.segments) {
            if (s.value != d.labelValue)
                continue;
            s.name = d.name;
            if (d.color) {
                s.color = *d.color;
                s.colorGiven = true;
            }
        }
    }
}

LabelMap slicerLayeredMap(NrrdLabelLayers&& in, const std::string& path) {
    if (in.layers.empty())
        throw InputError(path + ": the segmentation holds no layers");
    const std::vector<SlicerSegment> declared = slicerSegments(in.header.keyValues, path);
    std::map<std::pair<int, int>, int> idOf;  // (layer, value) -> segment value
    LabelMap m;
    m.grid = in.grid;
    m.sourcePath = path;
    for (std::size_t n = 0; n < declared.size(); ++n) {
        const SlicerSegment& d = declared[n];
        if (d.layer < 0 || d.layer >= int(in.layers.size()))
            throw InputError(path + ": segment \"" + d.name + "\" lies in layer " +
                             std::to_string(d.layer) + " of " + std::to_string(in.layers.size()));
        if (!idOf.emplace(std::pair{d.layer, d.labelValue}, int(n) + 1).second)
            throw InputError(path + ": two segments share label value " +
                             std::to_string(d.labelValue) + " in layer " + std::to_string(d.layer));
        m.segments.push_back(Segment{int(n) + 1, d.name, d.color.value_or(labelColor(int(n) + 1)),
                                     d.color.has_value()});
    }
    std::vector<bool> used(m.segments.size() + 1, false);
    for (std::size_t l = 0; l < in.layers.size(); ++l) {
        std::vector<uint16_t>& layer = in.layers[l];
        for (uint16_t& v : layer) {
            if (v == 0)
                continue;
            auto it = idOf.find({int(l), v});
            if (it == idOf.end()) {
                const int id = int(m.segments.size()) + 1;
                if (id > 65535)
                    throw InputError(path + ": more than 65535 segments");
                m.segments.push_back(
                    Segment{id, "label " + std::to_string(v) + " (layer " + std::to_string(l) + ")",
                            labelColor(id)});
                used.push_back(false);
                it = idOf.emplace(std::pair{int(l), int(v)}, id).first;
            }
            v = uint16_t(it->second);
            used[std::size_t(it->second)] = true;
        }
    }
    // Segments without a voxel are left out of the table, as for other maps.
    std::vector<Segment> present;
    for (const Segment& s : m.segments)
        if (used[std::size_t(s.value)])
            present.push_back(s);
    m.segments = std::move(present);
    m.labels = std::move(in.layers.front());
    for (std::size_t l = 1; l < in.layers.size(); ++l)
        m.moreLayers.push_back(std::move(in.layers[l]));
    return m;
}

}  // namespace cv::io
