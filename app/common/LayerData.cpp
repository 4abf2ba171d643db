#include "app/common/LayerData.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <sstream>

#include "app/common/TransferFunctions.h"
#include "core/Error.h"
#include "io/MeshReader.h"
#include "render/passes/LayerPlan.h"
#include "segmentation/LabelOps.h"
#include "segmentation/MeshIndicator.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::app {

namespace {

// Names compare without case, and with spaces, '-' and '_' alike ("Kidney left" = "kidney_left").
std::string normalizedName(const std::string& s) {
    std::string out;
    for (unsigned char c : s)
        out += (c == ' ' || c == '-') ? '_' : char(std::tolower(c));
    return out;
}

}  // namespace

int findSegment(const LabelMap& map, const std::string& part) {
    char* end = nullptr;
    const long v = std::strtol(part.c_str(), &end, 10);
    if (!part.empty() && *end == '\0') {
        if (!map.find(int(v)))
            throw InputError(map.sourcePath + ": no voxel carries label " + part);
        return int(v);
    }
    for (const Segment& s : map.segments)
        if (normalizedName(s.name) == normalizedName(part))
            return s.value;
    std::string names;
    for (std::size_t i = 0; i < map.segments.size() && i < 12; ++i)
        names += (i ? ", " : "") + map.segments[i].name;
    throw InputError(map.sourcePath + ": no segment named \"" + part + "\" (there are: " + names +
                     (map.segments.size() > 12 ? ", ..." : "") + ")");
}

void resolveSegmentLayers(render::ViewSettings& settings, const Study& study,
                          const std::vector<bool>& keepColor) {
    for (std::size_t i = 0; i < settings.layers.size(); ++i) {
        render::Layer& l = settings.layers[i];
        if (l.source != render::LayerSource::Segment)
            continue;
        if (!study.labels)
            throw InputError("segment layer \"" + l.name + "\" needs a label map (--labels FILE)");
        l.segments.clear();
        std::stringstream parts(l.name);
        std::string part;
        while (std::getline(parts, part, '+'))
            l.segments.push_back(findSegment(*study.labels, part));
        std::sort(l.segments.begin(), l.segments.end());
        l.segments.erase(std::unique(l.segments.begin(), l.segments.end()), l.segments.end());
        if (i >= keepColor.size() || !keepColor[i])
            l.color = layerColor(*study.labels->find(l.segments.front()));
    }
}

std::array<float, 3> layerColor(const Segment& s) {
    return {s.color[0] / 255.0f, s.color[1] / 255.0f, s.color[2] / 255.0f};
}

render::Layer focusSegmentLayer(const Segment& s, render::SurfaceShader shader) {
    render::Layer l;
    l.role = render::LayerRole::Focus;
    l.source = render::LayerSource::Segment;
    l.segments = {s.value};
    l.name = s.name;
    l.shader = shader;
    l.color = layerColor(s);
    l.opacity = s.opacity;
    return l;
}

void provideLayerData(render::Renderer& renderer, const render::ViewSettings& settings,
                      const Study& study) {
    std::optional<seg::LabelExtents> extents;  // every label's box: one pass for all the layers
    seg::Scratch scratch;                      // and one set of intermediate buffers
    for (const render::Layer& l : settings.layers) {
        const render::DataKey key = l.key();
        if (l.source == render::LayerSource::Segment && !renderer.hasField(key)) {
            if (!study.labels)
                throw InputError("segment layers need a label map (--labels FILE)");
            if (!extents)
                extents = seg::labelExtents(*study.labels);
            renderer.setField(key,
                              seg::smoothedIndicator(*study.labels, *extents, l.segments, scratch));
        } else if (l.source == render::LayerSource::Volume &&
                   !renderer.hasTransferFunction(l.transferFunction)) {
            // Read once per renderer: later settings changes (a hotspot move) read nothing.
            renderer.setTransferFunction(l.transferFunction,
                                         transferFunctionNamed(l.transferFunction));
        } else if (l.source == render::LayerSource::Mesh && !renderer.hasMesh(key)) {
            const Mesh mesh = io::readMesh(l.meshPath);
            renderer.setMesh(key, mesh);
            // A mesh focus is a target of distance importance through its field, on voxels as
            // fine as the CT's finest spacing.
            if (l.role == render::LayerRole::Focus) {
                const Vec3 sp = study.volume.grid.spacing;
                renderer.setField(render::meshFieldKey(l),
                                  seg::meshIndicator(mesh, std::min({sp.x, sp.y, sp.z})));
            }
        }
    }
}

}  // namespace clearview::app
