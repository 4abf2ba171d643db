// The readout under the cursor: which surface the ray meets first (focus or context), where in
// LPS mm, the HU there, and from a context surface the distance to each focus segment; plus the
// short note drawn beside the cursor. Worked out from the renderer's probe of one pixel; distances
// printed as fine as the CT's voxels allow (app/common/Proximity.h, distanceText).
#pragma once

#include <QString>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/Volume.h"
#include "render/Renderer.h"
#include "segmentation/SignedDistance.h"

namespace clearview::app {

// Per segment layer key: the signed distance to its surface.
using DistanceFields = std::map<render::DataKey, std::shared_ptr<const seg::SignedDistanceField>>;

struct CursorReadout {
    QString text;  // for the status bar; empty off the data
    QString
        note;  // beside the cursor: the first focus segment's distance, else the normal distance
};

// shown: the settings of the probed frame (its layers in the probe's order). Under distance
// importance a focus deeper than the distance scale is said to be beyond it: the context stays
// shut there.
CursorReadout describeProbe(const render::PixelProbe& probe, const render::ViewSettings& shown,
                            const Volume& ct, const DistanceFields& distances);

}  // namespace clearview::app
