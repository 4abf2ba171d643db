#include "io/SliceGeometry.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "io/data/Error.h"

namespace cv::io {

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 sliceNormal(const SlicePlacement& s) { return normalize(cross(s.rowDirection, s.colDirection)); }

std::string mm(double v) {
    std::ostringstream o;
    o.setf(std::ios::fixed);
    o.precision(v < 10 ? 2 : 1);
    o << v;
    return o.str();
}

}  // namespace

std::vector<std::size_t> sortSlices(const std::vector<SlicePlacement>& slices, const std::string& what) {
    if (slices.empty()) throw InputError(what + ": no slices");
    for (const SlicePlacement& s : slices) {
        const Vec3 n = cross(s.rowDirection, s.colDirection);
        bool finite = std::isfinite(s.columnSpacing) && std::isfinite(s.rowSpacing);
        for (int a = 0; a < 3; ++a)
            finite = finite && std::isfinite(s.position[a]) && std::isfinite(s.rowDirection[a]) && std::isfinite(s.colDirection[a]);
        if (!finite || !(s.columnSpacing > 0) || !(s.rowSpacing > 0))
            throw InputError(what + ": a slice's position, orientation or pixel spacing is not a valid number");
        if (std::abs(length(n) - 1) > 1e-3 || std::abs(dot(s.rowDirection, s.colDirection)) > 1e-3)
            throw InputError(what + ": a slice's orientation is not two perpendicular unit vectors");
    }
    const SlicePlacement& first = slices.front();
    for (const SlicePlacement& s : slices) {
        if (std::abs(dot(s.rowDirection, first.rowDirection) - 1) > 1e-4 ||
            std::abs(dot(s.colDirection, first.colDirection) - 1) > 1e-4)
            throw InputError(what + ": the series mixes slice orientations; open one orientation at a time");
        if (std::abs(s.columnSpacing - first.columnSpacing) > 1e-4 || std::abs(s.rowSpacing - first.rowSpacing) > 1e-4)
            throw InputError(what + ": the series mixes pixel spacings (" + mm(first.columnSpacing) + " and " +
                             mm(s.columnSpacing) + " mm)");
    }
    const Vec3 n = sliceNormal(first);
    std::vector<std::size_t> order(slices.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return dot(slices[a].position, n) < dot(slices[b].position, n);
    });
    return order;
}

SliceSurvey surveySlices(const std::vector<SlicePlacement>& s) {
    SliceSurvey v;
    if (s.size() < 2) return v;
    const Vec3 n = sliceNormal(s.front());
    std::vector<double> gaps;
    for (std::size_t k = 1; k < s.size(); ++k) gaps.push_back(dot(s[k].position - s[k - 1].position, n));
    std::vector<double> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    v.finestDistance = sorted.front();
    v.coarsestDistance = sorted.back();
    v.medianDistance = sorted[sorted.size() / 2];
    if (v.finestDistance < 1e-3) throw InputError("two slices share one position; the series holds duplicates");
    v.gridDistance = std::max(v.finestDistance, v.medianDistance / 4);
    const Vec3 along = normalize(s.back().position - s.front().position);
    v.tiltDegrees = std::acos(std::min(1.0, std::abs(dot(along, n)))) * 180 / kPi;
    if (v.tiltDegrees > 0.05) {
        v.regular = false;
        v.notices.push_back("gantry tilt of " + mm(v.tiltDegrees) +
                            " degrees: resampled onto an unsheared grid along the slice normal");
    }
    // Runs of consecutive wide gaps are reported as one stretch.
    std::vector<std::string> missing;
    for (std::size_t k = 0; k < gaps.size(); ++k) {
        if (gaps[k] <= 1.5 * v.medianDistance) continue;
        std::size_t end = k;
        while (end + 1 < gaps.size() && gaps[end + 1] > 1.5 * v.medianDistance) ++end;
        missing.push_back(mm(dot(s[k].position, n)) + " to " + mm(dot(s[end + 1].position, n)) + " mm");
        k = end;
    }
    if (!missing.empty()) {
        std::string list;
        for (std::size_t i = 0; i < missing.size(); ++i) list += (i ? ", " : "") + missing[i];
        v.notices.push_back("slices missing between " + list + " along the slice normal: interpolated");
    }
    if (v.coarsestDistance > v.finestDistance * 1.01 + 1e-3) {
        v.regular = false;
        v.notices.push_back("uneven slice distances (" + mm(v.finestDistance) + " to " + mm(v.coarsestDistance) +
                            " mm): resampled onto a regular grid of " + mm(v.gridDistance) + " mm");
    }
    return v;
}

Volume resampleSlices(const std::vector<SlicePlacement>& s, const std::vector<int16_t>& stack, int columns,
                      int rows, int16_t outside) {
    const SlicePlacement& f = s.front();
    const Vec3 r = normalize(f.rowDirection), c = normalize(f.colDirection), n = sliceNormal(f);
    const SliceSurvey survey = surveySlices(s);
    // At most the finest distance, and a whole number of steps from the first slice to the last,
    // so that both end slices lie on grid planes.
    const double range = dot(s.back().position - s.front().position, sliceNormal(f));
    const double dz = s.size() > 1 ? range / std::ceil(range / survey.gridDistance - 1e-9) : 1.0;
    // Slice k in the (r, c, n) frame: its pixel (0, 0) at (a_k, b_k, z_k).
    std::vector<double> a(s.size()), b(s.size()), z(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
        a[k] = dot(s[k].position, r);
        b[k] = dot(s[k].position, c);
        z[k] = dot(s[k].position, n);
    }
    const double sx = f.columnSpacing, sy = f.rowSpacing;
    const double aMin = *std::min_element(a.begin(), a.end()), aMax = *std::max_element(a.begin(), a.end());
    const double bMin = *std::min_element(b.begin(), b.end()), bMax = *std::max_element(b.begin(), b.end());
    Volume v;
    Grid& g = v.grid;
    g.spacing = {sx, sy, dz};
    g.direction = Mat3::fromColumns(r, c, n);
    // The grid starts at the lowest slice's plane and at the smallest in-plane offset, and keeps
    // the first slice's pixel lattice in-plane (shifts are whole pixels only by chance).
    const double a0 = a[0] - std::ceil((a[0] - aMin) / sx - 1e-6) * sx;
    const double b0 = b[0] - std::ceil((b[0] - bMin) / sy - 1e-6) * sy;
    // Sizes in doubles first: absurd positions must be refused, not overflow an int.
    const double nx = std::floor((aMax - a0) / sx + 1e-6) + columns, ny = std::floor((bMax - b0) / sy + 1e-6) + rows,
                 nz = std::round((z.back() - z.front()) / dz) + 1;
    const double voxels = nx * ny * nz;
    const double given = double(s.size()) * columns * rows;
    if (!std::isfinite(voxels) || nx > 1e6 || ny > 1e6 || nz > 1e6 || voxels > double(std::size_t(1) << 31) ||
        voxels > kMaxResampleGrowth * given)
        throw InputError("resampling this series would need " + std::to_string(std::llround(std::min(voxels, 1e18))) +
                         " voxels, more than " + std::to_string(int(kMaxResampleGrowth)) + " times the " +
                         std::to_string(std::llround(given)) + " it holds: its slices lie too far apart or too far "
                         "off their common axis");
    g.dims = {int(nx), int(ny), int(nz)};
    g.origin = r * a0 + c * b0 + n * z.front();
    v.voxels.assign(g.voxelCount(), outside);

    auto pixel = [&](std::size_t k, int col, int row) { return double(stack[(k * rows + row) * std::size_t(columns) + col]); };
    // Bilinear within slice k at continuous pixel (u, v); false outside its pixel-centre hull.
    auto sampleSlice = [&](std::size_t k, double u, double w, double& out) {
        if (u < -1e-6 || w < -1e-6 || u > columns - 1 + 1e-6 || w > rows - 1 + 1e-6) return false;
        u = std::clamp(u, 0.0, columns - 1.0);
        w = std::clamp(w, 0.0, rows - 1.0);
        const int u0 = std::min(int(u), columns - 2 < 0 ? 0 : columns - 2), w0 = std::min(int(w), rows - 2 < 0 ? 0 : rows - 2);
        const int u1 = std::min(u0 + 1, columns - 1), w1 = std::min(w0 + 1, rows - 1);
        const double fu = u - u0, fw = w - w0;
        out = (1 - fu) * (1 - fw) * pixel(k, u0, w0) + fu * (1 - fw) * pixel(k, u1, w0) +
              (1 - fu) * fw * pixel(k, u0, w1) + fu * fw * pixel(k, u1, w1);
        return true;
    };
    std::size_t k0 = 0;
    for (int kk = 0; kk < g.dims[2]; ++kk) {
        const double zz = z.front() + kk * dz;
        while (k0 + 2 < s.size() && z[k0 + 1] < zz - 1e-9) ++k0;
        const std::size_t k1 = std::min(k0 + 1, s.size() - 1);
        const double span = z[k1] - z[k0];
        const double t = span > 0 ? std::clamp((zz - z[k0]) / span, 0.0, 1.0) : 0.0;
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const double pa = a0 + i * sx, pb = b0 + j * sy;
                double v0 = 0, v1 = 0;
                const bool h0 = sampleSlice(k0, (pa - a[k0]) / sx, (pb - b[k0]) / sy, v0);
                const bool h1 = sampleSlice(k1, (pa - a[k1]) / sx, (pb - b[k1]) / sy, v1);
                double value;
                // Only where both bracketing slices reach (or on a slice's own plane): a value
                // taken from one slice alone would sit at the wrong depth.
                if (h0 && h1) value = (1 - t) * v0 + t * v1;
                else if (h0 && t < 1e-6) value = v0;
                else if (h1 && t > 1 - 1e-6) value = v1;
                else continue;
                v.voxels[g.linearIndex(i, j, kk)] = int16_t(std::lround(std::clamp(value, -32768.0, 32767.0)));
            }
    }
    return v;
}

}  // namespace cv::io
