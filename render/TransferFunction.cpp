#include "render/TransferFunction.h"

#include <algorithm>

namespace clearview::render {

std::array<float, 4> TransferFunction::at(double hu) const {
    if (points.empty())
        return {0, 0, 0, 0};
    auto rgba = [](const TransferPoint& p) {
        return std::array<float, 4>{p.rgb[0], p.rgb[1], p.rgb[2], p.opacity};
    };
    if (hu <= points.front().hu)
        return rgba(points.front());
    if (hu >= points.back().hu)
        return rgba(points.back());
    for (std::size_t i = 1; i < points.size(); ++i)
        if (hu <= points[i].hu) {
            const TransferPoint &a = points[i - 1], &b = points[i];
            const float w = b.hu > a.hu ? float((hu - a.hu) / (b.hu - a.hu)) : 1.0f;
            const auto ca = rgba(a), cb = rgba(b);
            return {ca[0] + w * (cb[0] - ca[0]), ca[1] + w * (cb[1] - ca[1]),
                    ca[2] + w * (cb[2] - ca[2]), ca[3] + w * (cb[3] - ca[3])};
        }
    return rgba(points.back());
}

std::vector<float> TransferFunction::table() const {
    std::vector<float> t(std::size_t(kColumns) * 4);
    for (int i = 0; i < kColumns; ++i) {
        const auto c = at(kHuMin + (kHuMax - kHuMin) * i / (kColumns - 1));
        std::copy(c.begin(), c.end(), t.begin() + std::ptrdiff_t(4) * i);
    }
    return t;
}

}  // namespace clearview::render
