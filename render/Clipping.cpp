#include "render/Clipping.h"

namespace clearview::render {

std::vector<ClipPlane> activeClipPlanes(const ViewSettings& s, const CameraFrame& camera) {
    std::vector<ClipPlane> planes;
    for (const ClipPlane& p : s.clipPlanes)
        planes.push_back({p.point, normalize(p.normal)});
    if (s.clipAtHotspot && s.hasFocusPoint)
        planes.push_back({s.focusPoint, camera.forward});
    return planes;
}

bool insideCut(const ViewSettings& s, const CameraFrame& camera, Vec3 p) {
    if (s.cropLps) {
        const CropBox& b = *s.cropLps;
        for (int a = 0; a < 3; ++a)
            if (p[a] < b.min[a] || p[a] > b.max[a])
                return false;
    }
    for (const ClipPlane& c : activeClipPlanes(s, camera))
        if (dot(p - c.point, c.normal) < 0)
            return false;
    return true;
}

}  // namespace clearview::render
