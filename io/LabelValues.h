// The one label validator: every label map read from a file (NIfTI, NRRD, Slicer .seg.nrrd,
// MetaImage) passes its stored values through LabelCheck before they become label values, and
// every --label-names file through parseLabelNames(). A label value is a whole number from 0 to
// 65535; anything else (NaN, negative, fractional, larger) is refused naming the value and the
// voxel, never wrapped or rounded; a CT (or other image) given as a label map is recognised by
// its values and refused as such. No ITK, VTK or DCMTK here.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

namespace clearview::io {

// The largest number of different label values a label map may hold before it is taken for an
// image: TotalSegmentator names 117 structures, the largest atlases some hundreds.
inline constexpr std::size_t kMaxDistinctLabels = 1000;

class LabelCheck {
  public:
    // The label value of stored value v at value index n (0 when v is not one; finish() refuses).
    uint16_t take(double v, std::size_t n) {
        if (v >= 0 && v <= 65535 && v == double(uint16_t(v))) {
            const auto l = uint16_t(v);
            if (!seen_[l]) {
                seen_[l] = true;
                ++distinct_;
            }
            note(v);
            return l;
        }
        bad(v, n);
        return 0;
    }
    // Throws InputError naming `path` and the first offending value and voxel (`layers` values a
    // voxel, `dims` the grid) when any value was not a label value.
    void finish(const std::string& path, const std::array<std::size_t, 3>& dims,
                std::size_t layers = 1) const;
    std::size_t distinct() const { return distinct_; }

  private:
    void note(double v) {
        if (!any_)
            lowest_ = highest_ = v;
        any_ = true;
        lowest_ = v < lowest_ ? v : lowest_;
        highest_ = v > highest_ ? v : highest_;
    }
    void bad(double v, std::size_t n);

    std::vector<bool> seen_ = std::vector<bool>(65536, false);
    std::size_t distinct_ = 0;
    std::unordered_set<double> otherValues_;  // at most kMaxDistinctLabels + 1 kept
    struct First {
        std::size_t count = 0, at = 0;
        double value = 0;
    };
    First nonFinite_, negative_, fractional_, tooLarge_;
    bool any_ = false;
    double lowest_ = 0, highest_ = 0;
};

// Names from the text of a TSV file of `label<TAB>name` lines (further columns ignored; a first
// line whose first field holds no digit is a header; empty lines and # comments skipped; a UTF-8
// byte order mark allowed). Refuses, naming `path` and the line: a label that is not a whole number
// from 0 to 65535, an empty name, a name longer than 256 bytes, with control characters or not
// UTF-8, one label given two different names, more than 65536 lines of labels. Label 0 (the
// background) is accepted and left out of the result.
std::map<int, std::string> parseLabelNames(const std::string& text, const std::string& path);

// Whether `s` is well-formed UTF-8.
bool validUtf8(const std::string& s);
// `s` with every ill-formed UTF-8 sequence and control character replaced by '?'.
std::string sanitizedUtf8(const std::string& s);

}  // namespace clearview::io
