// Transfer functions of volume layers: piecewise-linear colour and opacity (per millimetre) over
// HU. The renderer takes them as values (Renderer::setTransferFunction); reading presets and
// files is the application's (app/common/TransferFunctions.h).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace clearview::render {

struct TransferPoint {
    double hu = 0;
    std::array<float, 3> rgb{0, 0, 0};
    float opacity = 0;  // per millimetre of path
    bool operator==(const TransferPoint&) const = default;
};

struct TransferFunction {
    static constexpr int kColumns = 1024;  // table entries over [kHuMin, kHuMax]
    static constexpr double kHuMin = -1024, kHuMax = 3071;

    std::string name;
    std::vector<TransferPoint> points;  // ascending HU

    // RGBA at a HU value (linear between points, clamped at the ends).
    std::array<float, 4> at(double hu) const;
    // The table the GPU samples: kColumns RGBA entries.
    std::vector<float> table() const;
    bool operator==(const TransferFunction&) const = default;
};

}  // namespace clearview::render
