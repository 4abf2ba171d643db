#include "render/TransferFunction.h"

#include <nlohmann/json.hpp>

#include <algorithm>

#include "io/data/BoundedFile.h"
#include "io/data/Error.h"
#include "render/Embedded.h"

namespace cv::render {

std::array<float, 4> TransferFunction::at(double hu) const {
    if (points.empty()) return {0, 0, 0, 0};
    auto rgba = [](const TransferPoint& p) {
        return std::array<float, 4>{p.rgb[0], p.rgb[1], p.rgb[2], p.opacity};
    };
    if (hu <= points.front().hu) return rgba(points.front());
    if (hu >= points.back().hu) return rgba(points.back());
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
        std::copy(c.begin(), c.end(), t.begin() + 4 * i);
    }
    return t;
}

TransferFunction parseTransferFunction(const std::string& text, const std::string& what) {
    TransferFunction tf;
    try {
        const auto j = nlohmann::json::parse(text);
        tf.name = j.value("name", what);
        for (const auto& p : j.at("points")) {
            TransferPoint tp;
            tp.hu = p.at("hu").get<double>();
            const auto rgb = p.at("rgb");
            for (int c = 0; c < 3; ++c) tp.rgb[std::size_t(c)] = std::clamp(rgb.at(std::size_t(c)).get<float>(), 0.0f, 1.0f);
            tp.opacity = std::clamp(p.at("opacity").get<float>(), 0.0f, 1.0f);
            tf.points.push_back(tp);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(what + ": not a valid transfer function (" + e.what() + ")");
    }
    if (tf.points.empty()) throw InputError(what + ": a transfer function needs at least one point");
    std::stable_sort(tf.points.begin(), tf.points.end(),
                     [](const TransferPoint& a, const TransferPoint& b) { return a.hu < b.hu; });
    return tf;
}

std::vector<std::string> transferPresetNames() { return {"ct-soft-tissue", "ct-bone", "ct-angio"}; }

TransferFunction transferFunctionNamed(const std::string& nameOrPath) {
    if (nameOrPath.size() > 5 && nameOrPath.compare(nameOrPath.size() - 5, 5, ".json") == 0) {
        // A regular file of at most 16 MB: a pipe or /dev/zero is refused, never read.
        return parseTransferFunction(readWholeFile(nameOrPath, "the transfer function", kMaxTextFileBytes), nameOrPath);
    }
    return transferPreset(nameOrPath);
}

TransferFunction transferPreset(const std::string& name) {
    const embedded::File* f = embedded::resources().find("transfer-functions/" + name + ".json");
    if (!f) throw UsageError("no transfer function \"" + name + "\" (there are: ct-soft-tissue, ct-bone, ct-angio)");
    return parseTransferFunction(std::string(f->text()), name);
}

}  // namespace cv::render
