#include "io/LabelValues.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/Error.h"
#include "core/Text.h"
#include "io/VoxelData.h"

namespace clearview::io {

namespace {

const char* kWhatALabelIs =
    "a label map holds whole numbers from 0 to 65535 (0 for the background)";

}  // namespace

void LabelCheck::bad(double v, std::size_t n) {
    auto record = [&](First& f) {
        if (f.count++ == 0) {
            f.at = n;
            f.value = v;
        }
    };
    if (!std::isfinite(v)) {
        record(nonFinite_);
        return;
    }
    note(v);
    if (otherValues_.size() <= kMaxDistinctLabels)
        otherValues_.insert(v);
    if (v < 0)
        record(negative_);
    else if (v != std::floor(v))
        record(fractional_);
    else
        record(tooLarge_);
}

void LabelCheck::finish(const std::string& path, const std::array<std::size_t, 3>& dims,
                        std::size_t layers) const {
    auto where = [&](const First& f) {
        const std::size_t voxel = f.at / std::max<std::size_t>(layers, 1);
        std::string s = "voxel " + voxelIndexText(voxel, dims);
        if (layers > 1)
            s += " (layer " + std::to_string(f.at % layers) + ")";
        return s;
    };
    auto more = [](const First& f, const char* what) {
        return f.count > 1
                   ? " (and " + std::to_string(f.count - 1) + " more voxels hold " + what + ")"
                   : std::string();
    };
    if (nonFinite_.count > 0)
        throw InputError(
            path + ": " + where(nonFinite_) + " holds " +
            (std::isnan(nonFinite_.value) ? "NaN (not a number)" : "an infinite value") +
            more(nonFinite_, "values that are not numbers") + "; " + kWhatALabelIs);
    const std::size_t different = distinct_ + otherValues_.size();
    if (different > kMaxDistinctLabels || (negative_.count > 0 && lowest_ <= -100) ||
        (fractional_.count > 0 && otherValues_.size() > 100))
        throw InputError(
            path + ": holds " +
            (different > kMaxDistinctLabels ? "more than " + std::to_string(kMaxDistinctLabels)
                                            : std::to_string(different)) +
            " different values, from " + formatNumber(lowest_, 10) + " to " +
            formatNumber(highest_, 10) +
            ": this looks like a CT or other image, not a label map; " + kWhatALabelIs);
    if (negative_.count > 0)
        throw InputError(path + ": " + where(negative_) + " holds " +
                         formatNumber(negative_.value, 10) + ", a negative value" +
                         more(negative_, "negative values") + "; " + kWhatALabelIs);
    if (fractional_.count > 0)
        throw InputError(path + ": " + where(fractional_) + " holds " +
                         formatNumber(fractional_.value, 10) + ", not a whole number" +
                         more(fractional_, "fractions") + "; " + kWhatALabelIs);
    if (tooLarge_.count > 0)
        throw InputError(path + ": " + where(tooLarge_) + " holds " +
                         formatNumber(tooLarge_.value, 10) +
                         ", beyond the largest label value 65535" + more(tooLarge_, "such values") +
                         "; " + kWhatALabelIs);
}

bool validUtf8(const std::string& s) {
    std::size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        std::size_t n = 0;
        std::uint32_t cp = 0;
        if (c < 0x80) {
            ++i;
            continue;
        } else if ((c & 0xe0) == 0xc0) {
            n = 1;
            cp = c & 0x1f;
        } else if ((c & 0xf0) == 0xe0) {
            n = 2;
            cp = c & 0x0f;
        } else if ((c & 0xf8) == 0xf0) {
            n = 3;
            cp = c & 0x07;
        } else {
            return false;
        }
        for (std::size_t k = 1; k <= n; ++k) {
            if (i + k >= s.size())
                return false;
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xc0) != 0x80)
                return false;
            cp = (cp << 6) | (d & 0x3f);
        }
        // Overlong forms, surrogates and values beyond U+10FFFF are not UTF-8.
        if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
            cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff))
            return false;
        i += n + 1;
    }
    return true;
}

std::string sanitizedUtf8(const std::string& s) {
    std::string out;
    std::size_t i = 0;
    while (i < s.size()) {
        const auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x20 || c == 0x7f) {
            out += '?';
            ++i;
            continue;
        }
        if (c < 0x80) {
            out += char(c);
            ++i;
            continue;
        }
        // The longest well-formed sequence here, else one '?'.
        bool taken = false;
        for (std::size_t n = 2; n <= 4 && i + n <= s.size(); ++n)
            if (validUtf8(s.substr(i, n))) {
                out += s.substr(i, n);
                i += n;
                taken = true;
                break;
            }
        if (!taken) {
            out += '?';
            ++i;
        }
    }
    return out;
}

std::map<int, std::string> parseLabelNames(const std::string& text, const std::string& path) {
    std::map<int, std::string> names;
    std::map<int, int> lineOf;
    std::size_t pos = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
    int lineNo = 0;
    bool firstContent = true;
    std::size_t entries = 0;
    while (pos < text.size()) {
        std::size_t eol = text.find('\n', pos);
        if (eol == std::string::npos)
            eol = text.size();
        std::string line = text.substr(pos, eol - pos);
        pos = eol + 1;
        ++lineNo;
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#')
            continue;
        const std::string at = path + ", line " + std::to_string(lineNo);
        const auto tab = line.find('\t');
        const std::string first = line.substr(0, tab);
        char* end = nullptr;
        const long value = std::strtol(first.c_str(), &end, 10);
        const bool numeric = end != first.c_str() &&
                             first.find_first_not_of(" 0123456789+-") == std::string::npos &&
                             std::string(end).find_first_not_of(' ') == std::string::npos;
        // A header names its columns: its first field holds no digit ("label", "value", "index").
        const bool header = firstContent && first.find_first_of("0123456789") == std::string::npos;
        firstContent = false;
        if (header)
            continue;
        if (tab == std::string::npos)
            throw InputError(at + ": is not \"label<TAB>name\" (no tab character)");
        if (!numeric)
            throw InputError(at + ": the label \"" + sanitizedUtf8(first.substr(0, 40)) +
                             "\" is not a whole number");
        if (value < 0 || value > 65535)
            throw InputError(at + ": label " + std::to_string(value) +
                             " is not a label value (0 to 65535)");
        std::string name = line.substr(tab + 1);
        if (const auto next = name.find('\t'); next != std::string::npos)
            name.resize(next);
        const auto a = name.find_first_not_of(' '), b = name.find_last_not_of(' ');
        name = a == std::string::npos ? "" : name.substr(a, b - a + 1);
        if (name.empty())
            throw InputError(at + ": label " + std::to_string(value) + " has an empty name");
        if (name.size() > 256)
            throw InputError(at + ": the name of label " + std::to_string(value) +
                             " is longer than 256 bytes");
        if (!validUtf8(name))
            throw InputError(at + ": the name of label " + std::to_string(value) +
                             " is not UTF-8 text (save the file as UTF-8)");
        for (unsigned char c : name)
            if (c < 0x20 || c == 0x7f)
                throw InputError(at + ": the name of label " + std::to_string(value) +
                                 " holds a control character");
        if (++entries > 65536)
            throw InputError(path + ": names more than 65536 labels");
        if (value == 0)
            continue;  // the background
        const auto [it, inserted] = names.emplace(int(value), name);
        if (!inserted && it->second != name)
            throw InputError(at + ": label " + std::to_string(value) + " is named \"" + name +
                             "\" here but \"" + it->second + "\" on line " +
                             std::to_string(lineOf[int(value)]));
        if (inserted)
            lineOf[int(value)] = lineNo;
    }
    return names;
}

}  // namespace clearview::io
