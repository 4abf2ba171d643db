#include "app/common/TransferFunctions.h"

#include <nlohmann/json.hpp>

#include <algorithm>

#include "app/common/Resources.h"
#include "core/BoundedFile.h"
#include "core/Error.h"

namespace clearview::app {

using render::TransferFunction;
using render::TransferPoint;

TransferFunction parseTransferFunction(const std::string& text, const std::string& what) {
    TransferFunction tf;
    try {
        const auto j = nlohmann::json::parse(text);
        tf.name = j.value("name", what);
        for (const auto& p : j.at("points")) {
            TransferPoint tp;
            tp.hu = p.at("hu").get<double>();
            const auto& rgb = p.at("rgb");
            for (int c = 0; c < 3; ++c)
                tp.rgb[std::size_t(c)] =
                    std::clamp(rgb.at(std::size_t(c)).get<float>(), 0.0f, 1.0f);
            tp.opacity = std::clamp(p.at("opacity").get<float>(), 0.0f, 1.0f);
            tf.points.push_back(tp);
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(what + ": not a valid transfer function (" + e.what() + ")");
    }
    if (tf.points.empty())
        throw InputError(what + ": a transfer function needs at least one point");
    std::stable_sort(tf.points.begin(), tf.points.end(),
                     [](const TransferPoint& a, const TransferPoint& b) { return a.hu < b.hu; });
    return tf;
}

std::vector<std::string> transferPresetNames() {
    return {"ct-soft-tissue", "ct-bone", "ct-angio"};
}

TransferFunction transferFunctionNamed(const std::string& nameOrPath) {
    if (nameOrPath.size() > 5 && nameOrPath.compare(nameOrPath.size() - 5, 5, ".json") == 0) {
        // A regular file of at most 16 MB: a pipe or /dev/zero is refused, never read.
        return parseTransferFunction(
            readWholeFile(nameOrPath, "the transfer function", kMaxTextFileBytes), nameOrPath);
    }
    return transferPreset(nameOrPath);
}

TransferFunction transferPreset(const std::string& name) {
    const embedded::File* f = embedded::appResources().find("transfer-functions/" + name + ".json");
    if (!f)
        throw UsageError("no transfer function \"" + name +
                         "\" (there are: ct-soft-tissue, ct-bone, ct-angio)");
    return parseTransferFunction(std::string(f->text()), name);
}

}  // namespace clearview::app
