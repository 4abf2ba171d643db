// A CPU reference of the whole ClearView frame (extraction, normals, curvature, proximity,
// compositing), written from docs/RENDERING.md independently of the GL passes, for whole-frame
// comparison on tiny volumes in the tests. Slow by design: double precision, no skipping, one ray
// at a time. Test-only (the cv_render_reference target, tests/CMakeLists.txt): nothing shipped
// links it.
#pragma once

#include <map>
#include <string>

#include "core/Mesh.h"
#include "core/Volume.h"
#include "render/DataKey.h"
#include "render/Luts.h"
#include "render/PngImage.h"
#include "render/TransferFunction.h"
#include "render/ViewSettings.h"

namespace clearview::render::reference {

struct Scene {
    const Volume* ct = nullptr;
    std::map<DataKey, const Volume*> fields;  // segment indicators by Layer::key(), mesh fields
    std::map<DataKey, const Mesh*> meshes;    // by Layer::key()
    std::map<std::string, TransferFunction> transfers;  // by Layer::transferFunction
};

// The frame as OffscreenTarget::read() returns it: top row first, straight alpha.
RgbaImage renderFrame(const Scene& scene, const ViewSettings& settings, int width, int height,
                      const Luts& luts = defaultLuts());

}  // namespace clearview::render::reference
