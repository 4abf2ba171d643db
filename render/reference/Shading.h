// C++ twins of the GLSL shading, importance and curvature functions (shaders/lib/*.glsl), formula
// for formula (SPEC.md sections 2 and 3). Tests evaluate the GLSL on float targets and compare.
// Vectors are unit vectors in LPS: N outward normal, V surface->eye, L surface->light.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "io/data/Math.h"

namespace cv::render::reference {

using Rgb = std::array<double, 3>;

// A 256-entry RGB table over [0,1], looked up with linear interpolation between entries.
struct Lut {
    std::array<std::array<uint8_t, 3>, 256> entries{};

    Rgb operator()(double x) const {
        const double f = std::clamp(x, 0.0, 1.0) * 255.0;
        const int i0 = std::min(int(f), 254);
        const double w = f - i0;
        Rgb c;
        for (int ch = 0; ch < 3; ++ch)
            c[ch] = ((1 - w) * entries[i0][ch] + w * entries[i0 + 1][ch]) / 255.0;
        return c;
    }
};

inline double saturate(double x) { return std::clamp(x, 0.0, 1.0); }
inline Rgb scale(Rgb c, double s) { return {c[0] * s, c[1] * s, c[2] * s}; }
inline Rgb add(Rgb a, Rgb b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }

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
    return add(add(scale(diff, 0.8), scale(side, 0.25)), add(scale(hi, 0.15), Rgb{0.1 * Bp, 0.1 * Bp, 0.1 * Bp}));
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

// alpha = saturate(max(|C - P| / s, w I)).
inline double contextAlpha(Vec3 P, Vec3 C, double s, double w, double I) {
    return saturate(std::max(length(C - P) / s, w * I));
}

inline double borderScale(Vec3 P, Vec3 C, double s, double b) {
    const double r = length(P - C);
    return (r >= 0.95 * s && r <= s) ? 1 - b : 1;
}

// kappa(p) = sum over the 4 neighbours q of |N(p) - N(q)|, N(q) = 0 where q has no hit.
// normalAt(x, y, N) returns false where there is no hit or (x, y) is outside the image.
template <typename NormalAt>
double umbrellaCurvature(NormalAt normalAt, int x, int y) {
    auto get = [&](int qx, int qy) {
        Vec3 n;
        return normalAt(qx, qy, n) ? n : Vec3{};
    };
    const Vec3 n = get(x, y);
    return length(n - get(x + 1, y)) + length(n - get(x - 1, y)) + length(n - get(x, y + 1)) +
           length(n - get(x, y - 1));
}

}  // namespace cv::render::reference
