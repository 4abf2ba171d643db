#include "io/SlicerSegments.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "core/Error.h"
#include "io/LabelValues.h"

namespace clearview::io {

namespace {

// A whole number from header text, -1 when it is none (atoi's overflow is undefined).
long wholeNumber(const std::string& text) {
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    return end != text.c_str() && v >= 0 && v <= 1000000 ? v : -1;
}

// A name as a segment is chosen by it (the CLI's segment:NAME, the window's list): without case,
// spaces, '-' and '_' alike.
std::string comparable(const std::string& name) {
    std::string out;
    for (unsigned char c : name)
        out += (c == ' ' || c == '-') ? '_' : char(std::tolower(c));
    return out;
}

// "\"liver\" (label value 3)", and for several "a, b and c".
std::string listed(const std::vector<std::string>& items) {
    std::string out;
    const std::size_t shown = std::min<std::size_t>(items.size(), 6);
    for (std::size_t k = 0; k < shown; ++k)
        out += (k == 0 ? "" : k + 1 == items.size() ? " and " : ", ") + items[k];
    if (items.size() > shown)
        out += " and " + std::to_string(items.size() - shown) + " more";
    return out;
}

std::string segmentText(const SlicerSegment& d) {
    return "\"" + d.name + "\" (Segment" + std::to_string(d.index) + ", label value " +
           std::to_string(d.labelValue) +
           (d.layer > 0 ? ", layer " + std::to_string(d.layer) : "") + ")";
}

// The notice for declared segments that no voxel carries, or "".
std::string emptySegmentsNotice(const std::vector<const SlicerSegment*>& empty,
                                const std::string& path) {
    if (empty.empty())
        return {};
    std::vector<std::string> items;
    items.reserve(empty.size());
    for (const SlicerSegment* d : empty)
        items.push_back(segmentText(*d));
    return path + ": " + (empty.size() > 1 ? "segments " : "segment ") + listed(items) +
           (empty.size() > 1 ? " have no voxels; they are" : " has no voxels; it is") +
           " left out of the segment list";
}

}  // namespace

std::vector<SlicerSegment> slicerSegments(const std::map<std::string, std::string>& kv,
                                          const std::string& path,
                                          std::vector<std::string>* notices) {
    // Every SegmentN_Name, by N: a numbering with a gap still declares the segments after it.
    std::map<long, std::string> names;
    for (const auto& [key, value] : kv) {
        if (key.rfind("Segment", 0) != 0 || key.size() < 13 ||
            key.compare(key.size() - 5, 5, "_Name") != 0)
            continue;
        const std::string digits = key.substr(7, key.size() - 12);
        if (digits.empty() || digits.size() > 6 ||
            digits.find_first_not_of("0123456789") != std::string::npos ||
            (digits.size() > 1 && digits[0] == '0'))
            continue;
        names.emplace(std::stol(digits), value);
    }
    std::vector<SlicerSegment> out;
    std::map<std::string, std::size_t> byName;           // comparable name -> index in out
    std::map<std::pair<int, int>, std::size_t> byValue;  // (layer, value) -> index in out
    std::vector<long> missing;  // the first few SegmentN absent between others
    long missingCount = 0, expected = 0;
    for (const auto& [n, rawName] : names) {
        missingCount += n - expected;
        for (; expected < n && missing.size() < 6; ++expected)
            missing.push_back(expected);
        expected = n + 1;
        const std::string prefix = "Segment" + std::to_string(n) + "_";
        SlicerSegment s;
        s.index = int(n);
        // Names reach the window, JSON and DICOM: well-formed UTF-8 without control characters.
        s.name = sanitizedUtf8(rawName.substr(0, 256));
        if (s.name.empty())
            s.name = "segment " + std::to_string(n + 1);
        const auto value = kv.find(prefix + "LabelValue");
        s.labelValue = value == kv.end() ? int(n) + 1 : int(wholeNumber(value->second));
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
        if (const auto [it, fresh] = byName.emplace(comparable(s.name), out.size()); !fresh) {
            const SlicerSegment& other = out[it->second];
            throw InputError(path + ": two segments have the same name, " + segmentText(other) +
                             " and " + segmentText(s) +
                             ": which is which cannot be told; rename one of them");
        }
        if (const auto [it, fresh] = byValue.emplace(std::pair{s.layer, s.labelValue}, out.size());
            !fresh)
            throw InputError(path + ": two segments share label value " +
                             std::to_string(s.labelValue) + " in layer " + std::to_string(s.layer) +
                             ", \"" + out[it->second].name + "\" and \"" + s.name + "\"");
        out.push_back(s);
    }
    if (!missing.empty() && notices) {
        std::vector<std::string> items;
        items.reserve(missing.size());
        for (long n : missing)
            items.push_back("Segment" + std::to_string(n));
        if (missingCount > long(missing.size()))
            items.push_back(std::to_string(missingCount - long(missing.size())) + " more");
        notices->push_back(path + ": its segment fields skip " + listed(items) +
                           " (damaged or edited by hand?); the " + std::to_string(out.size()) +
                           " segments it declares were read");
    }
    return out;
}

void applySlicerSegments(LabelMap& m, const std::map<std::string, std::string>& kv,
                         const std::string& path) {
    std::vector<std::string> notices;
    const std::vector<SlicerSegment> declared = slicerSegments(kv, path, &notices);
    if (declared.empty())
        return;  // a plain label map: its values are its segments
    std::vector<const SlicerSegment*> empty;
    std::vector<bool> named(m.segments.size(), false);
    for (const SlicerSegment& d : declared) {
        if (d.layer != 0)
            throw InputError(path + ": segment \"" + d.name + "\" lies in layer " +
                             std::to_string(d.layer) + " but the file holds one layer");
        bool found = false;
        for (std::size_t k = 0; k < m.segments.size(); ++k) {
            Segment& s = m.segments[k];
            if (s.value != d.labelValue)
                continue;
            found = true;
            named[k] = true;
            s.name = d.name;
            if (d.color) {
                s.color = *d.color;
                s.colorGiven = true;
            }
        }
        if (!found)
            empty.push_back(&d);
    }
    if (const std::string notice = emptySegmentsNotice(empty, path); !notice.empty())
        notices.push_back(notice);
    std::vector<std::string> unnamed;
    for (std::size_t k = 0; k < m.segments.size(); ++k)
        if (!named[k])
            unnamed.push_back(std::to_string(m.segments[k].value));
    if (!unnamed.empty())
        notices.push_back(path + ": " + (unnamed.size() > 1 ? "label values " : "label value ") +
                          listed(unnamed) + (unnamed.size() > 1 ? " are" : " is") +
                          " carried by voxels but named by no segment of the file; listed as "
                          "\"label N\"");
    m.warnings.insert(m.warnings.end(), notices.begin(), notices.end());
}

LabelMap slicerLayeredMap(NrrdLabelLayers&& in, const std::string& path) {
    if (in.layers.empty())
        throw InputError(path + ": the segmentation holds no layers");
    LabelMap m;
    const std::vector<SlicerSegment> declared =
        slicerSegments(in.header.keyValues, path, &m.warnings);
    std::map<std::pair<int, int>, int> idOf;  // (layer, value) -> segment value
    m.grid = in.grid;
    m.sourcePath = path;
    for (std::size_t n = 0; n < declared.size(); ++n) {
        const SlicerSegment& d = declared[n];
        if (d.layer < 0 || d.layer >= int(in.layers.size()))
            throw InputError(path + ": segment \"" + d.name + "\" lies in layer " +
                             std::to_string(d.layer) + " of " + std::to_string(in.layers.size()));
        idOf.emplace(std::pair{d.layer, d.labelValue}, int(n) + 1);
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
    // Segments without a voxel are left out of the table, as for other maps, and said so; so are
    // the values no segment declares.
    std::vector<Segment> present;
    std::vector<const SlicerSegment*> empty;
    std::vector<std::string> unnamed;
    for (const Segment& s : m.segments) {
        if (!used[std::size_t(s.value)]) {
            empty.push_back(&declared[std::size_t(s.value) - 1]);
            continue;
        }
        present.push_back(s);
        if (std::size_t(s.value) > declared.size())
            unnamed.push_back(s.name.substr(6));  // "label 4 (layer 1)" -> "4 (layer 1)"
    }
    m.segments = std::move(present);
    if (const std::string notice = emptySegmentsNotice(empty, path); !notice.empty())
        m.warnings.push_back(notice);
    if (!unnamed.empty() && !declared.empty())
        m.warnings.push_back(path + ": " + (unnamed.size() > 1 ? "label values " : "label value ") +
                             listed(unnamed) + (unnamed.size() > 1 ? " are" : " is") +
                             " carried by voxels but named by no segment of the file; listed as "
                             "\"label N (layer L)\"");
    m.labels = std::move(in.layers.front());
    for (std::size_t l = 1; l < in.layers.size(); ++l)
        m.moreLayers.push_back(std::move(in.layers[l]));
    return m;
}

}  // namespace clearview::io
