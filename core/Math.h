// Small fixed-size vector and matrix types for patient-space geometry (LPS millimetres).
// Plain value types with no third-party dependency, shared by io, segmentation and render.
#pragma once

#include <array>
#include <cmath>

namespace clearview {

struct Vec3 {
    double x = 0, y = 0, z = 0;

    double& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
    double operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
    bool operator==(const Vec3&) const = default;
};

inline Vec3 operator+(Vec3 a, Vec3 b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator-(Vec3 a) {
    return {-a.x, -a.y, -a.z};
}
inline Vec3 operator*(Vec3 a, double s) {
    return {a.x * s, a.y * s, a.z * s};
}
inline Vec3 operator*(double s, Vec3 a) {
    return a * s;
}
inline Vec3 operator/(Vec3 a, double s) {
    return {a.x / s, a.y / s, a.z / s};
}
inline double dot(Vec3 a, Vec3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(Vec3 a) {
    return std::sqrt(dot(a, a));
}
inline Vec3 normalize(Vec3 a) {
    const double l = length(a);
    return l > 0 ? a / l : Vec3{};
}

// Row-major 3x3 matrix: m[r][c].
struct Mat3 {
    std::array<std::array<double, 3>, 3> m{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

    static Mat3 identity() { return {}; }
    static Mat3 diagonal(Vec3 d) {
        Mat3 r;
        r.m = {{{d.x, 0, 0}, {0, d.y, 0}, {0, 0, d.z}}};
        return r;
    }
    // Matrix whose columns are a, b, c.
    static Mat3 fromColumns(Vec3 a, Vec3 b, Vec3 c) {
        Mat3 r;
        r.m = {{{a.x, b.x, c.x}, {a.y, b.y, c.y}, {a.z, b.z, c.z}}};
        return r;
    }
    Vec3 column(int c) const { return {m[0][c], m[1][c], m[2][c]}; }
    Vec3 row(int r) const { return {m[r][0], m[r][1], m[r][2]}; }
};

inline Vec3 operator*(const Mat3& a, Vec3 v) {
    return {dot(a.row(0), v), dot(a.row(1), v), dot(a.row(2), v)};
}
inline Mat3 operator*(const Mat3& a, const Mat3& b) {
    Mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r.m[i][j] = dot(a.row(i), b.column(j));
    return r;
}
inline Mat3 transpose(const Mat3& a) {
    return Mat3::fromColumns(a.row(0), a.row(1), a.row(2));
}
inline double determinant(const Mat3& a) {
    return dot(a.row(0), cross(a.row(1), a.row(2)));
}
// Inverse by the adjugate; the caller guarantees a non-singular matrix (grids are validated).
inline Mat3 inverse(const Mat3& a) {
    const double det = determinant(a);
    const Vec3 r0 = cross(a.row(1), a.row(2)) / det;
    const Vec3 r1 = cross(a.row(2), a.row(0)) / det;
    const Vec3 r2 = cross(a.row(0), a.row(1)) / det;
    return Mat3::fromColumns(r0, r1, r2);
}

}  // namespace clearview
