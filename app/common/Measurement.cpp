#include "app/common/Measurement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/Error.h"
#include "core/Text.h"

namespace clearview::app {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Two unit vectors spanning the plane of unit normal n.
void planeAxes(Vec3 n, Vec3& u, Vec3& v) {
    const Vec3 e = std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    u = normalize(cross(n, e));
    v = cross(n, u);
}

std::size_t pointsNeeded(MeasurementKind k) {
    return k == MeasurementKind::Length ? 2 : 3;
}

}  // namespace

const char* kindName(MeasurementKind k) {
    static const char* names[] = {"length", "angle", "ellipse", "polygon"};
    return names[int(k)];
}

double lengthMm(const Measurement& m) {
    return m.points.size() >= 2 ? length(m.points[1] - m.points[0]) : 0.0;
}

double angleDeg(const Measurement& m) {
    if (m.points.size() < 3)
        return 0;
    const Vec3 a = m.points[0] - m.points[1], b = m.points[2] - m.points[1];
    const double la = length(a), lb = length(b);
    if (la < 1e-12 || lb < 1e-12)
        return 0;
    return std::acos(std::clamp(dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / kPi;
}

double areaMm2(const Measurement& m) {
    if (m.points.size() < 3)
        return 0;
    if (m.kind == MeasurementKind::Ellipse)
        return kPi * length(m.points[1] - m.points[0]) * length(m.points[2] - m.points[0]);
    if (m.kind != MeasurementKind::Polygon)
        return 0;
    Vec3 u, v;
    planeAxes(m.normal, u, v);
    double twice = 0;  // the shoelace formula in the plane's axes
    for (std::size_t i = 0; i < m.points.size(); ++i) {
        const Vec3 p = m.points[i], q = m.points[(i + 1) % m.points.size()];
        twice += dot(p, u) * dot(q, v) - dot(q, u) * dot(p, v);
    }
    return std::abs(twice) / 2;
}

bool roiContains(const Measurement& roi, Vec3 lps) {
    if (roi.points.size() < 3)
        return false;
    // Projected onto the plane: only the in-plane part counts.
    const Vec3 d0 = lps - roi.points[0];
    const Vec3 d = d0 - roi.normal * dot(d0, roi.normal);
    if (roi.kind == MeasurementKind::Ellipse) {
        const Vec3 a = roi.points[1] - roi.points[0], b = roi.points[2] - roi.points[0];
        const double aa = dot(a, a), bb = dot(b, b);
        if (aa < 1e-12 || bb < 1e-12)
            return false;
        const double x = dot(d, a) / aa, y = dot(d, b) / bb;
        return x * x + y * y <= 1 + 1e-9;
    }
    if (roi.kind != MeasurementKind::Polygon)
        return false;
    Vec3 u, v;
    planeAxes(roi.normal, u, v);
    const double px = dot(lps, u), py = dot(lps, v);
    bool inside = false;  // even-odd: crossings of a ray towards +u
    const std::size_t n = roi.points.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const double xi = dot(roi.points[i], u), yi = dot(roi.points[i], v);
        const double xj = dot(roi.points[j], u), yj = dot(roi.points[j], v);
        if ((yi > py) != (yj > py) && px < (xj - xi) * (py - yi) / (yj - yi) + xi)
            inside = !inside;
    }
    return inside;
}

RoiStats roiStats(const Measurement& roi, const Volume& volume) {
    RoiStats s;
    s.areaMm2 = areaMm2(roi);
    if (!roi.isRoi() || roi.points.size() < 3)
        return s;
    const Grid& g = volume.grid;
    const double h = sliceStepMm(g, roi.normal);
    // The voxels to look at: the index box around the shape's extent, thickened by the slab.
    std::vector<Vec3> extent;
    if (roi.kind == MeasurementKind::Ellipse) {
        const Vec3 c = roi.points[0], a = roi.points[1] - c, b = roi.points[2] - c;
        for (double sa : {-1.0, 1.0})
            for (double sb : {-1.0, 1.0})
                extent.push_back(c + a * sa + b * sb);
    } else {
        extent = roi.points;
    }
    int lo[3] = {std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                 std::numeric_limits<int>::max()};
    int hi[3] = {std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
                 std::numeric_limits<int>::min()};
    for (const Vec3& p : extent)
        for (double side : {-0.5, 0.5}) {
            const Vec3 idx = g.lpsToIndex(p + roi.normal * (side * h));
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], int(std::floor(idx[a])) - 1);
                hi[a] = std::max(hi[a], int(std::ceil(idx[a])) + 1);
            }
        }
    for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(lo[a], 0);
        hi[a] = std::min(hi[a], g.dims[a] - 1);
    }
    double sum = 0, sum2 = 0;
    s.minHu = std::numeric_limits<double>::infinity();
    s.maxHu = -std::numeric_limits<double>::infinity();
    for (int k = lo[2]; k <= hi[2]; ++k)
        for (int j = lo[1]; j <= hi[1]; ++j)
            for (int i = lo[0]; i <= hi[0]; ++i) {
                const Vec3 c = g.indexToLps({double(i), double(j), double(k)});
                const double off = dot(c - roi.points[0], roi.normal);
                if (off < -h / 2 || off >= h / 2 || !roiContains(roi, c))
                    continue;
                const double hu = volume.at(i, j, k);
                ++s.voxels;
                sum += hu;
                sum2 += hu * hu;
                s.minHu = std::min(s.minHu, hu);
                s.maxHu = std::max(s.maxHu, hu);
            }
    if (s.voxels == 0) {
        s.minHu = s.maxHu = 0;
        return s;
    }
    const double n = double(s.voxels);
    s.meanHu = sum / n;
    s.sdHu = std::sqrt(std::max(0.0, sum2 / n - s.meanHu * s.meanHu));
    s.voxelAreaMm2 = n * g.spacing.x * g.spacing.y * g.spacing.z / h;
    return s;
}

bool liesOn(const Measurement& m, const SlicePlane& plane, const Grid& grid) {
    if (m.in3D || m.points.empty() || std::abs(std::abs(dot(m.normal, plane.normal)) - 1) > 1e-6)
        return false;
    const double h = sliceStepMm(grid, plane.normal);
    return std::all_of(m.points.begin(), m.points.end(), [&](const Vec3& p) {
        return std::abs(dot(p - plane.centre, plane.normal)) < h / 2;
    });
}

std::string figuresText(const Measurement& m, const Volume& volume) {
    switch (m.kind) {
        case MeasurementKind::Length:
            return formatFixed(lengthMm(m), 1) + " mm";
        case MeasurementKind::Angle:
            return formatFixed(angleDeg(m), 1) + "\u00b0";
        case MeasurementKind::Ellipse:
        case MeasurementKind::Polygon: {
            const RoiStats s = roiStats(m, volume);
            return "mean " + formatFixed(s.meanHu, 1) + " HU  SD " + formatFixed(s.sdHu, 1) +
                   "  min " + formatFixed(s.minHu, 0) + "  max " + formatFixed(s.maxHu, 0) +
                   "  area " + formatFixed(s.areaMm2, 0) + " mm\u00b2 (" +
                   std::to_string(s.voxels) + " voxels)";
        }
    }
    return "";
}

Measurement rulerMeasurement(Vec3 a, Vec3 b) {
    Measurement m;
    m.kind = MeasurementKind::Length;
    m.in3D = true;
    m.points = {a, b};
    return m;
}

namespace {

const char* viewName(const Measurement& m) {
    return m.in3D ? "3d" : orientationName(m.view);
}

}  // namespace

nlohmann::ordered_json measurementToJson(const Measurement& m) {
    nlohmann::ordered_json points = nlohmann::ordered_json::array();
    for (const Vec3& p : m.points)
        points.push_back({p.x, p.y, p.z});
    return {{"kind", kindName(m.kind)},
            {"view", viewName(m)},
            {"normal", {m.normal.x, m.normal.y, m.normal.z}},
            {"points", points}};
}

Measurement measurementFromJson(const nlohmann::json& j, const std::string& what) {
    const std::string at = what + ": a measurement";
    if (!j.is_object())
        throw InputError(at + " is an object {\"kind\", \"view\", \"normal\", \"points\"}");
    for (auto it = j.begin(); it != j.end(); ++it)
        if (it.key() != "kind" && it.key() != "view" && it.key() != "normal" &&
            it.key() != "points")
            throw InputError(at + " has the unknown key \"" + it.key() + "\"");
    Measurement m;
    auto text = [&](const char* key) {
        if (!j.contains(key) || !j.at(key).is_string())
            throw InputError(at + " needs \"" + key + "\" as text");
        return j.at(key).get<std::string>();
    };
    auto vec = [&](const nlohmann::json& v, const char* key) {
        if (!v.is_array() || v.size() != 3)
            throw InputError(at + ": \"" + key + "\" must be three numbers [x, y, z] (LPS mm)");
        Vec3 out;
        for (int a = 0; a < 3; ++a) {
            const nlohmann::json& x = v[std::size_t(a)];
            if (!x.is_number() || !std::isfinite(x.get<double>()) ||
                std::abs(x.get<double>()) > 1e6)
                throw InputError(at + ": \"" + key + "\" must be three numbers within 1e6 mm");
            out[a] = x.get<double>();
        }
        return out;
    };
    const std::string kind = text("kind");
    bool known = false;
    for (MeasurementKind k : {MeasurementKind::Length, MeasurementKind::Angle,
                              MeasurementKind::Ellipse, MeasurementKind::Polygon})
        if (kind == kindName(k)) {
            m.kind = k;
            known = true;
        }
    if (!known)
        throw InputError(at + " has the unknown kind \"" + kind +
                         "\" (expected length, angle, ellipse or polygon)");
    const std::string view = text("view");
    const auto o = orientationNamed(view);
    if (!o && view != "3d")
        throw InputError(at + " has the unknown view \"" + view +
                         "\" (expected axial, coronal, sagittal, oblique or 3d)");
    m.in3D = !o;
    m.view = o.value_or(SliceOrientation::Axial);
    if (m.in3D && m.kind != MeasurementKind::Length)
        throw InputError(at + " in the 3d view must be a length (the 3D view's ruler), not " +
                         kind);
    if (!j.contains("normal"))
        throw InputError(at + " needs its plane's \"normal\"");
    const Vec3 n = vec(j.at("normal"), "normal");
    if (!(length(n) > 1e-9))
        throw InputError(at + ": its \"normal\" must not be zero");
    m.normal = std::abs(length(n) - 1) < 1e-12 ? n : normalize(n);
    if (!j.contains("points") || !j.at("points").is_array())
        throw InputError(at + " needs its \"points\" [[x, y, z], ...]");
    for (const nlohmann::json& p : j.at("points"))
        m.points.push_back(vec(p, "points"));
    const std::size_t need = pointsNeeded(m.kind);
    const bool countOk = m.kind == MeasurementKind::Polygon
                             ? m.points.size() >= need && m.points.size() <= 10000
                             : m.points.size() == need;
    if (!countOk)
        throw InputError(at + " of kind " + kind + " has " + std::to_string(m.points.size()) +
                         " points (" + (m.kind == MeasurementKind::Polygon ? "at least " : "") +
                         std::to_string(need) + " expected)");
    return m;
}

std::string measurementsCsv(const std::vector<Measurement>& list, const Volume& volume) {
    std::ostringstream out;
    out << "index,kind,view,slice,length_mm,angle_deg,mean_hu,sd_hu,min_hu,max_hu,area_mm2,"
           "voxels,points_lps_mm\n";
    for (std::size_t i = 0; i < list.size(); ++i) {
        const Measurement& m = list[i];
        SlicePlane p;
        p.normal = m.normal;
        p.centre = m.points.empty() ? Vec3{} : m.points[0];
        const SliceIndex s = sliceIndexOf(p, volume.grid, kSliceNumberTiltDeg);
        out << i + 1 << ',' << kindName(m.kind) << ',' << viewName(m) << ',';
        if (s.axis >= 0 && m.view != SliceOrientation::Oblique && !m.in3D)
            out << s.index + 1;
        out << ',';
        if (m.kind == MeasurementKind::Length)
            out << formatFixed(lengthMm(m), 2);
        out << ',';
        if (m.kind == MeasurementKind::Angle)
            out << formatFixed(angleDeg(m), 2);
        out << ',';
        if (m.isRoi()) {
            const RoiStats r = roiStats(m, volume);
            out << formatFixed(r.meanHu, 2) << ',' << formatFixed(r.sdHu, 2) << ','
                << formatFixed(r.minHu, 0) << ',' << formatFixed(r.maxHu, 0) << ','
                << formatFixed(r.areaMm2, 2) << ',' << r.voxels;
        } else {
            out << ",,,,,";
        }
        out << ",\"";
        for (std::size_t k = 0; k < m.points.size(); ++k)
            out << (k ? "; " : "") << formatFixed(m.points[k].x, 2) << ' '
                << formatFixed(m.points[k].y, 2) << ' ' << formatFixed(m.points[k].z, 2);
        out << "\"\n";
    }
    return out.str();
}

}  // namespace clearview::app
