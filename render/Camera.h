// The pinhole camera that looks at a volume from one of the patient's sides, in LPS mm.
// Shared by the GL passes (lib/camera.glsl), the CPU reference and the CLI's pixel picking.
#pragma once

#include <optional>

#include "core/Grid.h"
#include "render/ViewSettings.h"

namespace clearview::render {

struct CameraFrame {
    Vec3 eye;      // LPS mm
    Vec3 forward;  // unit, into the screen
    Vec3 right;    // unit, screen +x
    Vec3 up;       // unit, screen +y (upwards)
    double tanHalfX = 0, tanHalfY = 0;
    Vec3 target;  // LPS mm the camera orbits about (the volume's centre)

    // Ray direction (unit, LPS) through pixel (px, py) of a w x h image, origin top-left, pixel
    // centres at +0.5.
    Vec3 rayDirection(double px, double py, int w, int h) const;
    // Pixel (origin top-left) where an LPS point projects; empty behind the eye.
    std::optional<std::array<double, 2>> project(Vec3 lps, int w, int h) const;
    // Millimetres one pixel spans, in an image h pixels high, at the depth of `lps` along the view
    // (0 or less behind the eye).
    double mmPerPixelAt(Vec3 lps, int h) const;
};

// Vertical field of view (degrees) at zoom 1 for the shorter side of the image.
constexpr double kFieldOfViewDeg = 30.0;

CameraFrame makeCamera(const CameraSettings& settings, const Grid& grid, int width, int height);

// Where the light stands (LPS mm) for ViewSettings' light angles and offset, seen through `camera`.
Vec3 lightPosition(const CameraFrame& camera, double azimuthDeg, double elevationDeg,
                   Vec3 offsetMm);

}  // namespace clearview::render
