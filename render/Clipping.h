// What the crop box and the clip planes keep of the CT (ViewSettings: cropLps, clipPlanes,
// clipAtHotspot), in LPS mm, as the passes apply it (shaders/lib/clip.glsl).
#pragma once

#include <vector>

#include "render/Camera.h"
#include "render/ViewSettings.h"

namespace clearview::render {

// The settings' clip planes and, with clipAtHotspot and a focus point, the hotspot's plane: the
// one through the focus point facing the eye, keeping what lies beyond it along the view.
constexpr int kMaxActiveClipPlanes = ViewSettings::kMaxClipPlanes + 1;

// The half-spaces in force for a frame seen through `camera`, normals unit length.
std::vector<ClipPlane> activeClipPlanes(const ViewSettings& settings, const CameraFrame& camera);

// Whether the point (LPS mm) is kept by the crop box and by every plane of activeClipPlanes.
bool insideCut(const ViewSettings& settings, const CameraFrame& camera, Vec3 lps);

}  // namespace clearview::render
