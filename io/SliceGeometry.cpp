#include "io/SliceGeometry.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "core/Error.h"
#include "core/NoData.h"
#include "core/Text.h"
#include "core/Volume.h"

namespace clearview::io {

namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 sliceNormal(const SlicePlacement& s) {
    return normalize(cross(s.rowDirection, s.colDirection));
}

std::string mm(double v) {
    return formatFixed(v, v < 10 ? 2 : 1);
}

}  // namespace

std::vector<std::size_t> sortSlices(const std::vector<SlicePlacement>& slices,
                                    const std::string& what,
                                    const std::vector<std::string>& names) {
    if (slices.empty())
        throw InputError(what + ": no slices");
    auto named = [&](std::size_t k) { return k < names.size() ? names[k] : what; };
    for (std::size_t k = 0; k < slices.size(); ++k) {
        const SlicePlacement& s = slices[k];
        bool finite = std::isfinite(s.columnSpacing) && std::isfinite(s.rowSpacing);
        for (int a = 0; a < 3; ++a)
            finite = finite && std::isfinite(s.position[a]) && std::isfinite(s.rowDirection[a]) &&
                     std::isfinite(s.colDirection[a]);
        if (!finite || !(s.columnSpacing > 0) || !(s.rowSpacing > 0))
            throw InputError(
                named(k) +
                ": a slice's position, orientation or pixel spacing is not a valid number");
        if (std::abs(length(s.rowDirection) - 1) > 1e-3 ||
            std::abs(length(s.colDirection) - 1) > 1e-3 ||
            std::abs(dot(s.rowDirection, s.colDirection)) > 1e-3)
            throw InputError(named(k) +
                             ": a slice's orientation is not two perpendicular unit vectors");
    }
    const SlicePlacement& first = slices.front();
    for (std::size_t k = 0; k < slices.size(); ++k) {
        const SlicePlacement& s = slices[k];
        if (std::abs(dot(s.rowDirection, first.rowDirection) - 1) > 1e-4 ||
            std::abs(dot(s.colDirection, first.colDirection) - 1) > 1e-4)
            throw InputError(
                named(k) + ": the series mixes slice orientations; open one orientation at a time");
        if (std::abs(s.columnSpacing - first.columnSpacing) > 1e-4 ||
            std::abs(s.rowSpacing - first.rowSpacing) > 1e-4)
            throw InputError(named(k) + ": the series mixes pixel spacings (" +
                             mm(first.columnSpacing) + " and " + mm(s.columnSpacing) + " mm)");
    }
    const Vec3 n = sliceNormal(first);
    std::vector<std::size_t> order(slices.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return dot(slices[a].position, n) < dot(slices[b].position, n);
    });
    return order;
}

namespace {

double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

}  // namespace

SeriesLayout layoutSeries(const std::vector<SlicePlacement>& slices,
                          const std::vector<std::string>& names, const std::string& what) {
    SeriesLayout out;
    const std::vector<std::size_t> sorted = sortSlices(slices, what, names);
    auto named = [&](std::size_t k) {
        return k < names.size() ? names[k] : "slice " + std::to_string(k + 1);
    };
    const SlicePlacement& f = slices[sorted.front()];
    const Vec3 r = f.rowDirection, c = f.colDirection, n = sliceNormal(f);
    // Half a millimetre, or a pixel where pixels are larger: well above the rounding of written
    // positions, far below a slice of another scan.
    const double tolerance = std::max({0.5, f.columnSpacing, f.rowSpacing});
    auto inPlane = [&](std::size_t a, std::size_t b) {
        const Vec3 d = slices[a].position - slices[b].position;
        return std::hypot(dot(d, r), dot(d, c));
    };

    // Positions: slices at one place are copies (the first is kept).
    std::vector<std::size_t> left;
    int copies = 0, crowded = 0;
    std::string firstCopy;
    for (std::size_t i = 0; i < sorted.size();) {
        std::size_t j = i + 1;
        while (j < sorted.size() &&
               dot(slices[sorted[j]].position - slices[sorted[i]].position, n) < 1e-3)
            ++j;
        for (std::size_t k = i + 1; k < j; ++k) {
            if (inPlane(sorted[k], sorted[i]) > tolerance)
                throw InputError(named(sorted[k]) + " lies in the plane of " + named(sorted[i]) +
                                 " but " + mm(inPlane(sorted[k], sorted[i])) +
                                 " mm beside it: the series mixes slices of "
                                 "different scans (two studies under one Series Instance UID?)");
            if (firstCopy.empty())
                firstCopy = named(sorted[k]);
            ++copies;
        }
        crowded += j - i > 1 ? 1 : 0;
        left.push_back(sorted[i]);
        i = j;
    }
    if (left.size() == 1 && slices.size() > 1)
        throw InputError(what + ": all " + std::to_string(slices.size()) +
                         " slices lie at one position (" + mm(dot(f.position, n)) +
                         " mm along the slice normal): repeated images of one place, "
                         "not a volume; the slice distance cannot be known");
    if (crowded >= 2 && 4 * crowded >= int(left.size()))
        throw InputError(
            what + ": " + std::to_string(crowded) + " of the " + std::to_string(left.size()) +
            " slice positions hold more than one slice (" + firstCopy +
            ", ...): the series holds two "
            "stacks at the same places (two scans or phases under one Series Instance UID) and "
            "ClearView cannot tell which slice belongs to which");
    if (copies > 0)
        out.notices.push_back(std::to_string(copies) +
                              " slice(s) at a position already taken were left out (" + firstCopy +
                              (copies > 1 ? ", ..." : "") + ")");

    // One line through every position: in-plane offsets (a, b) linear in the depth z. The line is
    // fitted robustly (medians of slopes between slices half the stack apart), and compared with
    // the untilted line (no slope) so that, among three slices, the odd one is the one named.
    if (left.size() >= 3) {
        const std::size_t m = left.size(), h = (m + 1) / 2;
        std::vector<double> a(m), b(m), z(m);
        for (std::size_t k = 0; k < m; ++k) {
            a[k] = dot(slices[left[k]].position, r);
            b[k] = dot(slices[left[k]].position, c);
            z[k] = dot(slices[left[k]].position, n);
        }
        std::vector<double> sa, sb;
        for (std::size_t k = 0; k + h < m; ++k) {
            sa.push_back((a[k + h] - a[k]) / (z[k + h] - z[k]));
            sb.push_back((b[k + h] - b[k]) / (z[k + h] - z[k]));
        }
        struct Fit {
            std::vector<double> off;
            int outliers = 0;
            std::size_t worst = 0;
        };
        auto fit = [&](double slopeA, double slopeB) {
            std::vector<double> ia(m), ib(m);
            for (std::size_t k = 0; k < m; ++k) {
                ia[k] = a[k] - slopeA * z[k];
                ib[k] = b[k] - slopeB * z[k];
            }
            const double a0 = median(ia), b0 = median(ib);
            Fit result;
            result.off.resize(m);
            for (std::size_t k = 0; k < m; ++k) {
                result.off[k] = std::hypot(ia[k] - a0, ib[k] - b0);
                if (!(result.off[k] <= tolerance))
                    ++result.outliers;
                if (!(result.off[k] <= result.off[result.worst]))
                    result.worst = k;
            }
            return result;
        };
        const Fit untilted = fit(0, 0), tilted = fit(median(sa), median(sb));
        const Fit& best = tilted.outliers < untilted.outliers ? tilted : untilted;
        if (best.outliers > 0) {
            const std::string worst = named(left[best.worst]);
            const std::string offBy =
                std::isfinite(best.off[best.worst]) && best.off[best.worst] < 1e7
                    ? mm(best.off[best.worst]) + " mm"
                    : "kilometres";
            if (best.outliers == 1)
                throw InputError(worst + " lies " + offBy +
                                 " off the line through the other slices' positions "
                                 "(more than " +
                                 mm(tolerance) +
                                 " mm): it does not belong to this stack (another "
                                 "scan under the same Series Instance UID, or a wrong Image "
                                 "Position (Patient))");
            throw InputError(what + ": " + std::to_string(best.outliers) + " of " +
                             std::to_string(m) +
                             " slices lie off the line through the others' positions (up to " +
                             offBy + ", " + worst +
                             "): the series mixes slices of different scans (two studies under one "
                             "Series Instance "
                             "UID?) and is not read as one volume");
        }
    }
    out.order = left;
    return out;
}

SliceSurvey surveySlices(const std::vector<SlicePlacement>& s, bool fillGaps) {
    SliceSurvey v;
    if (s.size() < 2)
        return v;
    const Vec3 n = sliceNormal(s.front());
    std::vector<double> gaps;
    for (std::size_t k = 1; k < s.size(); ++k)
        gaps.push_back(dot(s[k].position - s[k - 1].position, n));
    std::vector<double> sorted = gaps;
    std::sort(sorted.begin(), sorted.end());
    v.finestDistance = sorted.front();
    v.coarsestDistance = sorted.back();
    v.medianDistance = sorted[sorted.size() / 2];
    if (v.finestDistance < 1e-3)
        throw InputError("two slices share one position; the series holds duplicates");
    v.gridDistance = std::max(v.finestDistance, v.medianDistance / 4);
    const Vec3 along = normalize(s.back().position - s.front().position);
    v.tiltDegrees = std::acos(std::min(1.0, std::abs(dot(along, n)))) * 180 / kPi;
    if (v.tiltDegrees > 0.05) {
        v.regular = false;
        v.notices.push_back("gantry tilt of " + mm(v.tiltDegrees) +
                            " degrees: resampled onto an unsheared grid along the slice normal");
        v.reconstructions.push_back("gantry tilt of " + mm(v.tiltDegrees) + " degrees corrected");
    }
    // Positions off the straight line from the first slice to the last (within layoutSeries'
    // tolerance): above a tenth of a pixel each slice is resampled where its tags put it.
    double offLine = 0;
    const double depth = dot(s.back().position - s.front().position, n);
    for (const SlicePlacement& p : s) {
        const double t = depth > 0 ? dot(p.position - s.front().position, n) / depth : 0;
        offLine = std::max(
            offLine, length(p.position -
                            (s.front().position + (s.back().position - s.front().position) * t)));
    }
    if (offLine > 0.1 * std::min(s.front().columnSpacing, s.front().rowSpacing)) {
        v.regular = false;
        v.notices.push_back(
            "slice positions up to " + mm(offLine) +
            " mm off a straight line: resampled so that every slice lies where its tags put it");
        v.reconstructions.emplace_back("slices resampled to where their positions put them");
    }
    // Between two slices, a stretch wider than twice the usual distance holds no data
    // (docs/RENDERING.md, "No data"): it is left empty, unless asked to be interpolated. Narrower
    // wide stretches are interpolated with a notice, runs of them reported as one.
    std::vector<std::string> interpolated, empty, filled;
    std::vector<double> widestInterpolated;  // the widest distance in each interpolated run
    for (std::size_t k = 0; k < gaps.size(); ++k) {
        if (gaps[k] <= 1.5 * v.medianDistance)
            continue;
        auto stretch = [&](std::size_t first, std::size_t last) {
            return mm(dot(s[first].position, n)) + " and " + mm(dot(s[last + 1].position, n)) +
                   " mm";
        };
        if (gaps[k] > kNoDataFactor * v.medianDistance) {
            SliceGap gap;
            gap.fromMm = dot(s[k].position, n);
            gap.toMm = dot(s[k + 1].position, n);
            gap.filled = fillGaps;
            v.gaps.push_back(gap);
            (fillGaps ? filled : empty).push_back(stretch(k, k));
            v.regular = false;  // the grid has planes of no data, or interpolated ones
            continue;
        }
        std::size_t end = k;
        while (end + 1 < gaps.size() && gaps[end + 1] > 1.5 * v.medianDistance &&
               gaps[end + 1] <= kNoDataFactor * v.medianDistance)
            ++end;
        interpolated.push_back(stretch(k, end));
        widestInterpolated.push_back(*std::max_element(gaps.begin() + std::ptrdiff_t(k),
                                                       gaps.begin() + std::ptrdiff_t(end) + 1));
        k = end;
    }
    if (!fillGaps && int(v.gaps.size()) > kMaxNoDataSlabs)
        throw InputError(std::to_string(v.gaps.size()) +
                         " stretches of the series hold no slices (between " + empty.front() +
                         ", ...): ClearView shows at most " + std::to_string(kMaxNoDataSlabs) +
                         " as no data; --fill-gaps interpolates them instead");
    auto listed = [](const std::vector<std::string>& stretches) {
        std::string list;
        for (std::size_t i = 0; i < stretches.size(); ++i)
            list += (i ? (i + 1 == stretches.size() ? " and between " : ", between ") : "") +
                    stretches[i];
        return list;
    };
    if (!empty.empty())
        v.notices.push_back("no slices between " + listed(empty) +
                            " along the slice normal: no data there, not interpolated "
                            "(--fill-gaps interpolates)");
    if (!filled.empty())
        v.notices.push_back("no slices between " + listed(filled) +
                            " along the slice normal: interpolated as asked (--fill-gaps); what "
                            "is shown there is not in the data");
    // Slices farther apart than usual, yet within twice the usual distance, are slices of the
    // series (a coarser part, or one slice missing): interpolated between, and said so.
    if (!interpolated.empty())
        v.notices.push_back("slices farther apart than the usual " + mm(v.medianDistance) +
                            " mm between " + listed(interpolated) +
                            " along the slice normal: interpolated between them");
    for (std::size_t i = 0; i < interpolated.size(); ++i)
        v.reconstructions.push_back("interpolated between " + interpolated[i] + " (slices up to " +
                                    mm(widestInterpolated[i]) + " mm apart)");
    for (const SliceGap& g : v.gaps)
        v.reconstructions.push_back((g.filled ? "interpolated between " : "no data between ") +
                                    mm(g.fromMm) + " and " + mm(g.toMm) + " mm");
    // Uneven apart from the stretches of no data: those are left empty on a grid of the slices'
    // own distance, so a series with slices taken out of it is read as it was, not resampled.
    double coarsest = v.finestDistance;
    for (const double d : gaps)
        if (d <= kNoDataFactor * v.medianDistance || fillGaps)
            coarsest = std::max(coarsest, d);
    if (coarsest > v.finestDistance * 1.01 + 1e-3) {
        v.regular = false;
        v.notices.push_back("uneven slice distances (" + mm(v.finestDistance) + " to " +
                            mm(coarsest) + " mm): resampled onto a regular grid of " +
                            mm(v.gridDistance) + " mm");
        v.reconstructions.push_back("resampled onto a regular grid of " + mm(v.gridDistance) +
                                    " mm (slice distances " + mm(v.finestDistance) + " to " +
                                    mm(coarsest) + " mm)");
    }
    return v;
}

Grid resampledGrid(const std::vector<SlicePlacement>& s, int columns, int rows,
                   std::size_t maxVoxels) {
    if (s.empty() || columns < 1 || rows < 1)
        throw InputError("no slices to resample");
    const SlicePlacement& f = s.front();
    const Vec3 r = normalize(f.rowDirection), c = normalize(f.colDirection), n = sliceNormal(f);
    const SliceSurvey survey = surveySlices(s);
    // At most the finest distance, and a whole number of steps from the first slice to the last,
    // so that both end slices lie on grid planes.
    const double range = dot(s.back().position - s.front().position, n);
    const double dz = s.size() > 1 ? range / std::ceil(range / survey.gridDistance - 1e-9) : 1.0;
    std::vector<double> a(s.size()), b(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
        a[k] = dot(s[k].position, r);
        b[k] = dot(s[k].position, c);
    }
    const double sx = f.columnSpacing, sy = f.rowSpacing;
    const double aMin = *std::min_element(a.begin(), a.end()),
                 aMax = *std::max_element(a.begin(), a.end());
    const double bMin = *std::min_element(b.begin(), b.end()),
                 bMax = *std::max_element(b.begin(), b.end());
    Grid g;
    g.spacing = {sx, sy, dz};
    g.direction = Mat3::fromColumns(r, c, n);
    // The grid starts at the lowest slice's plane and at the smallest in-plane offset, and keeps
    // the first slice's pixel lattice in-plane (shifts are whole pixels only by chance).
    const double a0 = a[0] - std::ceil((a[0] - aMin) / sx - 1e-6) * sx;
    const double b0 = b[0] - std::ceil((b[0] - bMin) / sy - 1e-6) * sy;
    // Sizes in doubles first: absurd positions must be refused, not overflow an int.
    const double nx = std::floor((aMax - a0) / sx + 1e-6) + columns,
                 ny = std::floor((bMax - b0) / sy + 1e-6) + rows, nz = std::round(range / dz) + 1;
    const double voxels = nx * ny * nz;
    const double given = double(s.size()) * columns * rows;
    if (!std::isfinite(voxels) || nx > 1e6 || ny > 1e6 || nz > 1e6 ||
        voxels > kMaxResampleGrowth * given)
        throw InputError("resampling this series would need " +
                         std::to_string(std::llround(std::min(voxels, 1e18))) +
                         " voxels, more than " + std::to_string(int(kMaxResampleGrowth)) +
                         " times the " + std::to_string(std::llround(given)) +
                         " it holds: its slices lie too far apart or too far "
                         "off their common axis");
    if (voxels > double(maxVoxels))
        throw InputError("resampling this series onto a regular grid would need " +
                         std::to_string(std::llround(voxels)) + " voxels (" +
                         std::to_string(std::llround(voxels * 2 / (1 << 20))) +
                         " MB), more than the volume budget of " +
                         std::to_string(maxVoxels * 2 >> 20) + " MB (--volume-budget)");
    g.dims = {int(nx), int(ny), int(nz)};
    g.origin = r * a0 + c * b0 + n * dot(f.position, n);
    return g;
}

Volume resampleSlices(const std::vector<SlicePlacement>& s, const std::vector<int16_t>& stack,
                      int columns, int rows, int16_t outside, std::size_t maxVoxels,
                      const std::vector<SliceGap>& gaps) {
    const SlicePlacement& f = s.front();
    const Vec3 r = normalize(f.rowDirection), c = normalize(f.colDirection), n = sliceNormal(f);
    Volume v;
    v.grid = resampledGrid(s, columns, rows, maxVoxels);
    const Grid& g = v.grid;
    if (stack.size() < s.size() * std::size_t(columns) * std::size_t(rows))
        throw InputError("the slices hold fewer pixels than their sizes say");
    // Slice k in the (r, c, n) frame: its pixel (0, 0) at (a_k, b_k, z_k).
    std::vector<double> a(s.size()), b(s.size()), z(s.size());
    for (std::size_t k = 0; k < s.size(); ++k) {
        a[k] = dot(s[k].position, r);
        b[k] = dot(s[k].position, c);
        z[k] = dot(s[k].position, n);
    }
    const double sx = g.spacing.x, sy = g.spacing.y, dz = g.spacing.z;
    const double a0 = dot(g.origin, r), b0 = dot(g.origin, c);
    v.voxels.assign(g.voxelCount(), outside);

    auto pixel = [&](std::size_t k, int col, int row) {
        return double(stack[(k * rows + row) * std::size_t(columns) + col]);
    };
    // Bilinear within slice k at continuous pixel (u, v); false outside its pixel-centre hull.
    auto sampleSlice = [&](std::size_t k, double u, double w, double& out) {
        if (u < -1e-6 || w < -1e-6 || u > columns - 1 + 1e-6 || w > rows - 1 + 1e-6)
            return false;
        u = std::clamp(u, 0.0, columns - 1.0);
        w = std::clamp(w, 0.0, rows - 1.0);
        const int u0 = std::min(int(u), columns - 2 < 0 ? 0 : columns - 2),
                  w0 = std::min(int(w), rows - 2 < 0 ? 0 : rows - 2);
        const int u1 = std::min(u0 + 1, columns - 1), w1 = std::min(w0 + 1, rows - 1);
        const double fu = u - u0, fw = w - w0;
        out = (1 - fu) * (1 - fw) * pixel(k, u0, w0) + fu * (1 - fw) * pixel(k, u1, w0) +
              (1 - fu) * fw * pixel(k, u0, w1) + fu * fw * pixel(k, u1, w1);
        return true;
    };
    v.gaps = gaps;
    // Within a pixel's width of a slice's plane the plane is the slice's own, whatever rounding
    // the positions carry: a series with slices taken out keeps its values exactly.
    const double onSlice = 1e-4 * dz;
    std::size_t k0 = 0;
    for (int kk = 0; kk < g.dims[2]; ++kk) {
        const double zz = z.front() + kk * dz;
        while (k0 + 2 < s.size() && z[k0 + 1] < zz - onSlice)
            ++k0;
        const std::size_t k1 = std::min(k0 + 1, s.size() - 1);
        const double span = z[k1] - z[k0];
        double t = span > 0 ? std::clamp((zz - z[k0]) / span, 0.0, 1.0) : 0.0;
        if (std::abs(zz - z[k0]) <= onSlice)
            t = 0;
        else if (std::abs(zz - z[k1]) <= onSlice)
            t = 1;
        // A plane strictly inside a stretch of no data is left without data (`outside`).
        bool noData = false;
        for (SliceGap& gap : v.gaps)
            if (!gap.filled && t > 0 && t < 1 && std::abs(z[k0] - gap.fromMm) < onSlice &&
                std::abs(z[k1] - gap.toMm) < onSlice) {
                gap.firstPlane = gap.firstPlane > gap.lastPlane ? kk : gap.firstPlane;
                gap.lastPlane = kk;
                noData = true;
            }
        if (noData)
            continue;
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const double pa = a0 + i * sx, pb = b0 + j * sy;
                double v0 = 0, v1 = 0;
                const bool h0 = sampleSlice(k0, (pa - a[k0]) / sx, (pb - b[k0]) / sy, v0);
                const bool h1 = sampleSlice(k1, (pa - a[k1]) / sx, (pb - b[k1]) / sy, v1);
                double value;
                // Only where both bracketing slices reach (or on a slice's own plane): a value
                // taken from one slice alone would sit at the wrong depth.
                if (h0 && h1)
                    value = (1 - t) * v0 + t * v1;
                else if (h0 && t < 1e-6)
                    value = v0;
                else if (h1 && t > 1 - 1e-6)
                    value = v1;
                else
                    continue;
                v.voxels[g.linearIndex(i, j, kk)] =
                    int16_t(std::lround(std::clamp(value, double(kVoxelMin), double(kVoxelMax))));
            }
    }
    return v;
}

}  // namespace clearview::io
