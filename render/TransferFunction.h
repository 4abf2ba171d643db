// Transfer functions of volume layers: piecewise-linear colour and opacity (per millimetre) over
// HU, from presets shipped as JSON in resources/transfer-functions/ (embedded) or given as points.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace cv::render {

struct TransferPoint {
    double hu = 0;
    std::array<float, 3> rgb{0, 0, 0};
    float opacity = 0;  // per millimetre of path
    bool operator==(const TransferPoint&) const = default;
};

struct TransferFunction {
    static constexpr int kColumns = 1024;   // table entries over [kHuMin, kHuMax]
    static constexpr double kHuMin = -1024, kHuMax = 3071;

    std::string name;
    std::vector<TransferPoint> points;  // ascending HU

    // RGBA at a HU value (linear between points, clamped at the ends).
    std::array<float, 4> at(double hu) const;
    // The table the GPU samples: kColumns RGBA entries.
    std::vector<float> table() const;
};

// Preset names: "ct-soft-tissue", "ct-bone", "ct-angio". Throws cv::UsageError for others.
TransferFunction transferPreset(const std::string& name);
std::vector<std::string> transferPresetNames();
// A preset name, or the path of a JSON file of one's own (ending in .json) with the presets' form:
// {"name": ..., "points": [{"hu": -100, "rgb": [r, g, b], "opacity": per_mm}, ...]}.
// Throws cv::UsageError for an unknown preset, cv::InputError for an unreadable file.
TransferFunction transferFunctionNamed(const std::string& nameOrPath);
// Parses the JSON of a preset file. Throws cv::InputError naming `what`.
TransferFunction parseTransferFunction(const std::string& json, const std::string& what);

}  // namespace cv::render
