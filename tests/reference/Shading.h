// C++ twins of the GLSL shading, importance and curvature functions (shaders/lib/*.glsl), formula
// for formula (docs/RENDERING.md, 6 and 7). Tests evaluate the GLSL on float targets and compare.
// Vectors are unit vectors in LPS: N outward normal, V surface->eye, L surface->light.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/Math.h"
#include "render/Luts.h"

namespace clearview::render::reference {

using Rgb = std::array<double, 3>;

inline double saturate(double x) {
    return std::clamp(x, 0.0, 1.0);
}
inline Rgb scale(Rgb c, double s) {
    return {c[0] * s, c[1] * s, c[2] * s};
}
inline Rgb add(Rgb a, Rgb b) {
    return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}

inline Rgb shadeBone(const Lut& lut, Vec3 N, Vec3 V, Vec3 L) {
    const double A = 0.5 * dot(N, L) + 0.5;
    const double B = 0.7 - 0.3 * dot(L, V);
    const double Cb = B * (0.5 - 0.5 * dot(N, V));
    return lut(saturate(0.6 * A + 0.5 * Cb));
}

inline Rgb skinShadowShift(Rgb c, double A) {
    const double s = saturate((0.5 - A) * 2.0);
    return {c[0], c[1] * (1 - 0.35 * s), c[2] * (1 - 0.45 * s)};
}

inline Rgb shadeSkin(const Lut& lut, Vec3 N, Vec3 V, Vec3 L) {
    const double NV = dot(N, V);
    const double A = 0.5 * dot(N, L) + 0.45;
    const double B = 0.6 - 0.4 * dot(L, V);
    const Vec3 R = 2.0 * NV * N - V;
    const double Bp = std::pow(saturate(dot(R, L)), 4.0);
    const double Cs = 0.5 * B * Bp + 0.5;
    const double D = 0.9 * std::pow(saturate(1 - NV), 3.0);
    const Rgb diff = skinShadowShift(lut(A), A);
    const Rgb side = scale(lut(Cs), 1 - NV);
    const Rgb hi = lut(D);
    return add(add(scale(diff, 0.8), scale(side, 0.25)),
               add(scale(hi, 0.15), Rgb{0.1 * Bp, 0.1 * Bp, 0.1 * Bp}));
}

inline Rgb shadeDiffuse(Rgb albedo, double ambient, Vec3 N, Vec3 L) {
    return scale(albedo, ambient + (1 - ambient) * std::max(dot(N, L), 0.0));
}

inline Rgb shadeGooch(Rgb albedo, Vec3 N, Vec3 L) {
    const double k = 0.5 * (1 + dot(N, L));
    const Rgb cool = add({0, 0, 0.55}, scale(albedo, 0.25));
    const Rgb warm = add({0.3, 0.3, 0}, scale(albedo, 0.6));
    return add(scale(cool, 1 - k), scale(warm, k));
}

// Distance (mm) from a context point P to the hotspot: to C (sphere), or to the view ray through
// C (lens; axis: unit vector from the eye to C).
inline double hotspotDistance(Vec3 P, Vec3 C, Vec3 axis, bool lens) {
    const Vec3 d = P - C;
    return lens ? length(d - dot(d, axis) * axis) : length(d);
}

// alpha = saturate(max(dist / s, w I)).
inline double contextAlpha(double dist, double s, double w, double I) {
    return saturate(std::max(dist / s, w * I));
}

// Where the ray eye + t dir (dir unit) meets the hotspot's back: the sphere's far side, or the
// lens's plane through C facing the eye within s of the axis; -1 where it misses.
inline double innerContextDepth(Vec3 eye, Vec3 dir, Vec3 C, Vec3 axis, double s, bool lens) {
    const Vec3 e = C - eye;
    if (lens) {
        const double t = dot(e, axis) / std::max(dot(dir, axis), 1e-6);
        return t > 0 && hotspotDistance(eye + t * dir, C, axis, true) <= s ? t : -1;
    }
    const double a = dot(e, dir), h = s * s - (dot(e, e) - a * a);
    return h >= 0 && a + std::sqrt(h) > 0 ? a + std::sqrt(h) : -1;
}

// saturate((v - (level - W/2)) / W), W = max(window, 1).
inline double windowGrey(double v, double window, double level) {
    const double w = std::max(window, 1.0);
    return saturate((v - (level - 0.5 * w)) / w);
}

// The ring where dist = s, antialiased, widthPx pixels wide; mmPerPx: dist's change per pixel.
inline double borderScale(double dist, double mmPerPx, double s, double b, double widthPx) {
    const double px = std::abs(dist - s) / std::max(mmPerPx, 1e-6);
    return 1 - b * saturate(0.5 * widthPx + 0.5 - px);
}

// kappa(p) = sum over the 4 neighbours q of |N(p) - N(q)|, N(q) = 0 where q has no hit; the
// neighbours max(1, round(scalePx)) pixels away, kappa scaled by min(scalePx, 1); neighbours
// outside the image count as p itself. normalAt(x, y, N) returns false where there is no hit;
// inside(x, y) whether the pixel lies in the image.
template <typename NormalAt, typename Inside>
double umbrellaCurvature(NormalAt normalAt, Inside inside, int x, int y, double scalePx) {
    auto get = [&](int qx, int qy) {
        Vec3 n;
        return normalAt(qx, qy, n) ? n : Vec3{};
    };
    const int o = std::max(1, int(std::lround(scalePx)));
    const Vec3 n = get(x, y);
    double k = 0;
    for (const auto& [qx, qy] :
         {std::pair{x + o, y}, std::pair{x - o, y}, std::pair{x, y + o}, std::pair{x, y - o}})
        if (inside(qx, qy))
            k += length(n - get(qx, qy));
    return k * std::min(scalePx, 1.0);
}

}  // namespace clearview::render::reference
