// The skin and bone lookup tables (docs/RENDERING.md, 1.6), shipped as 256x1 PNG images in
// resources/ and embedded in cv_render at build time: built-in data of the skin and bone shaders.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace clearview::render {

// A 256-entry RGB table over [0,1], looked up with linear interpolation between entries (the
// GPU's linear filtering of the 256x1 texture, render/passes/Passes.h uploadLut).
struct Lut {
    std::array<std::array<uint8_t, 3>, 256> entries{};

    std::array<double, 3> operator()(double x) const {
        const double f = std::clamp(x, 0.0, 1.0) * 255.0;
        const int i0 = std::min(int(f), 254);
        const double w = f - i0;
        std::array<double, 3> c;
        for (int ch = 0; ch < 3; ++ch)
            c[ch] = ((1 - w) * entries[i0][ch] + w * entries[i0 + 1][ch]) / 255.0;
        return c;
    }
};

struct Luts {
    Lut skin;
    Lut bone;
};

// Decodes the embedded resources/luts/{skin,bone}.png. Throws clearview::Error if they are
// malformed.
const Luts& defaultLuts();

}  // namespace clearview::render
