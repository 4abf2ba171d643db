#include "render/Camera.h"

#include <algorithm>
#include <cmath>

namespace clearview::render {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Rotation of v about the unit axis k by angle a (radians), Rodrigues' formula.
Vec3 rotate(Vec3 v, Vec3 k, double a) {
    return v * std::cos(a) + cross(k, v) * std::sin(a) + k * (dot(k, v) * (1 - std::cos(a)));
}

// Forward and up vectors of each standard view, patient upright (LPS: +x left, +y posterior,
// +z superior). Anterior: the camera stands in front of the patient, the patient's left on the
// screen's right.
void viewBasis(ViewDirection v, Vec3& forward, Vec3& up) {
    switch (v) {
        case ViewDirection::Anterior:
            forward = {0, 1, 0};
            up = {0, 0, 1};
            break;
        case ViewDirection::Posterior:
            forward = {0, -1, 0};
            up = {0, 0, 1};
            break;
        case ViewDirection::Left:
            forward = {-1, 0, 0};
            up = {0, 0, 1};
            break;
        case ViewDirection::Right:
            forward = {1, 0, 0};
            up = {0, 0, 1};
            break;
        case ViewDirection::Superior:
            forward = {0, 0, -1};
            up = {0, -1, 0};
            break;
        case ViewDirection::Inferior:
            forward = {0, 0, 1};
            up = {0, -1, 0};
            break;
    }
}

}  // namespace

CameraFrame makeCamera(const CameraSettings& s, const Grid& grid, int width, int height) {
    Vec3 f, u;
    viewBasis(s.view, f, u);
    const double az = s.azimuthDeg * kPi / 180, el = s.elevationDeg * kPi / 180;
    const Vec3 superior{0, 0, 1};
    f = rotate(f, superior, az);
    u = rotate(u, superior, az);
    // A positive elevation raises the camera: it looks down on the patient (turning about the
    // screen's right axis by -el tips the view direction downwards).
    const Vec3 r0 = normalize(cross(f, u));
    f = rotate(f, r0, -el);
    u = rotate(u, r0, -el);

    CameraFrame c;
    c.forward = normalize(f);
    c.up = normalize(u);
    c.right = normalize(cross(c.forward, c.up));
    const Vec3 centre = grid.centerLps();

    const double t = std::tan(kFieldOfViewDeg * 0.5 * kPi / 180);
    const double aspect = height > 0 ? double(width) / height : 1.0;
    const double zoom = s.zoom > 0 ? s.zoom : 1.0;
    c.tanHalfY = (aspect >= 1 ? t : t / aspect) / zoom;
    c.tanHalfX = (aspect >= 1 ? t * aspect : t) / zoom;
    // Far enough that the volume's corners fit the image at zoom 1 in this view and in the same
    // view turned by quarter turns about the patient's long axis, so an orbit keeps its scale.
    const double fitX = (aspect >= 1 ? t * aspect : t) * 0.92,
                 fitY = (aspect >= 1 ? t : t / aspect) * 0.92;
    Vec3 f0, u0;
    viewBasis(s.view, f0, u0);
    double distance = 1.0;
    for (int quarter = 0; quarter < 4; ++quarter) {
        const Vec3 qf = rotate(f0, superior, quarter * kPi / 2),
                   qu = rotate(u0, superior, quarter * kPi / 2);
        const Vec3 qr = cross(qf, qu);
        for (const Vec3& corner : grid.cornersLps()) {
            const Vec3 d = corner - centre;
            const double z = dot(d, qf);
            distance = std::max(
                {distance, std::abs(dot(d, qr)) / fitX - z, std::abs(dot(d, qu)) / fitY - z});
        }
    }
    c.target = centre + c.right * s.panRightMm + c.up * s.panUpMm;
    c.eye = c.target - c.forward * distance;
    return c;
}

Vec3 CameraFrame::rayDirection(double px, double py, int w, int h) const {
    const double nx = 2 * px / w - 1;
    const double ny = 1 - 2 * py / h;
    return normalize(forward + right * (nx * tanHalfX) + up * (ny * tanHalfY));
}

std::optional<std::array<double, 2>> CameraFrame::project(Vec3 lps, int w, int h) const {
    const Vec3 d = lps - eye;
    const double z = dot(d, forward);
    if (z <= 1e-9)
        return std::nullopt;
    const double nx = dot(d, right) / z / tanHalfX;
    const double ny = dot(d, up) / z / tanHalfY;
    return std::array<double, 2>{(nx + 1) * 0.5 * w, (1 - ny) * 0.5 * h};
}

Vec3 lightPosition(const CameraFrame& c, double azimuthDeg, double elevationDeg, Vec3 offsetMm) {
    // The eye seen from the orbit centre, turned right-left about up, then up-down about right.
    const double az = azimuthDeg * kPi / 180, el = elevationDeg * kPi / 180;
    const Vec3 back = c.eye - c.target;
    const double d = length(back);
    const Vec3 dir =
        normalize(std::cos(el) * (std::cos(az) * normalize(back) + std::sin(az) * c.right) +
                  std::sin(el) * c.up);
    return c.target + d * dir + offsetMm;
}

double CameraFrame::mmPerPixelAt(Vec3 lps, int h) const {
    // The image spans 2 z tan(fov/2) mm at distance z along the view.
    return 2 * dot(lps - eye, forward) * tanHalfY / std::max(h, 1);
}

}  // namespace clearview::render
