#include "app/common/SegmentColors.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>

#include "app/common/Resources.h"

namespace clearview::app {

namespace {

using Rgb = std::array<uint8_t, 3>;

std::vector<std::string> words(const std::string& name) {
    std::vector<std::string> out(1);
    for (unsigned char c : name) {
        if (c == ' ' || c == '-' || c == '_') {
            if (!out.back().empty())
                out.emplace_back();
        } else {
            out.back() += char(std::tolower(c));
        }
    }
    if (out.back().empty())
        out.pop_back();
    return out;
}

std::string joined(const std::vector<std::string>& w) {
    std::string s;
    for (const std::string& x : w)
        s += (s.empty() ? "" : "_") + x;
    return s;
}

// The table, by the names as words joined with '_' ("kidney_right").
const std::map<std::string, Rgb>& table() {
    static const std::map<std::string, Rgb> t = [] {
        std::map<std::string, Rgb> out;
        const embedded::File* f =
            embedded::appResources().find("segment-colors/anatomy-colors.tsv");
        if (!f)
            return out;
        std::istringstream in{std::string(f->text())};
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty() || line[0] == '#')
                continue;
            std::istringstream row(line);
            std::string name;
            int r = 0, g = 0, b = 0;
            if (std::getline(row, name, '\t') && row >> r >> g >> b)
                out.emplace(joined(words(name)), Rgb{uint8_t(r), uint8_t(g), uint8_t(b)});
        }
        return out;
    }();
    return t;
}

// RGB distance weighted as the eye weighs it ("redmean").
double distance(const Rgb& a, const Rgb& b) {
    const double rm = (a[0] + b[0]) / 2.0, dr = a[0] - b[0], dg = a[1] - b[1], db = a[2] - b[2];
    return std::sqrt((2 + rm / 256) * dr * dr + 4 * dg * dg + (2 + (255 - rm) / 256) * db * db);
}

Rgb fromHsv(double hueDeg, double s, double v) {
    const double h = std::fmod(hueDeg, 360.0) / 60.0, c = v * s;
    const double x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
    double rgb[3] = {0, 0, 0};
    const int sector = std::min(int(h), 5);
    const int order[6][3] = {{0, 1, 2}, {1, 0, 2}, {1, 2, 0}, {2, 1, 0}, {2, 0, 1}, {0, 2, 1}};
    // In sector k the channels order[k] take c, x and 0.
    rgb[order[sector][0]] = c;
    rgb[order[sector][1]] = x;
    return {uint8_t(std::lround((rgb[0] + m) * 255)), uint8_t(std::lround((rgb[1] + m) * 255)),
            uint8_t(std::lround((rgb[2] + m) * 255))};
}

// sRGB (D65) to CIE L*a*b* and back.
double toLinear(double c) {
    c /= 255;
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double fromLinear(double c) {
    c = std::clamp(c, 0.0, 1.0);
    return 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
}
constexpr double kWhite[3] = {0.95047, 1.0, 1.08883};

}  // namespace

std::array<double, 3> rgbToLab(const std::array<uint8_t, 3>& rgb) {
    const double r = toLinear(rgb[0]), g = toLinear(rgb[1]), b = toLinear(rgb[2]);
    const double xyz[3] = {0.4124 * r + 0.3576 * g + 0.1805 * b,
                           0.2126 * r + 0.7152 * g + 0.0722 * b,
                           0.0193 * r + 0.1192 * g + 0.9505 * b};
    double f[3];
    for (int i = 0; i < 3; ++i) {
        const double t = xyz[i] / kWhite[i];
        f[i] = t > 216.0 / 24389 ? std::cbrt(t) : (24389.0 / 27 * t + 16) / 116;
    }
    return {116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])};
}

std::array<uint8_t, 3> labToRgb(const std::array<double, 3>& lab) {
    const double fy = (lab[0] + 16) / 116, fx = fy + lab[1] / 500, fz = fy - lab[2] / 200;
    auto inverse = [](double f) {
        return f * f * f > 216.0 / 24389 ? f * f * f : (116 * f - 16) * 27 / 24389;
    };
    const double x = inverse(fx) * kWhite[0], y = inverse(fy) * kWhite[1],
                 z = inverse(fz) * kWhite[2];
    const double r = 3.2406 * x - 1.5372 * y - 0.4986 * z,
                 g = -0.9689 * x + 1.8758 * y + 0.0415 * z,
                 b = 0.0557 * x - 0.2040 * y + 1.0570 * z;
    return {uint8_t(std::lround(fromLinear(r))), uint8_t(std::lround(fromLinear(g))),
            uint8_t(std::lround(fromLinear(b)))};
}

double colorDifference(const std::array<uint8_t, 3>& a, const std::array<uint8_t, 3>& b) {
    const auto p = rgbToLab(a), q = rgbToLab(b);
    return std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
}

std::array<uint8_t, 3> apartFromSkin(const std::array<uint8_t, 3>& color) {
    if (colorDifference(color, kSkinReference) >= kMinSkinContrast)
        return color;
    // Darker in the same hue first (a liver stays a liver, only deeper), then more saturated.
    std::array<double, 3> lab = rgbToLab(color);
    const std::array<double, 3> skin = rgbToLab(kSkinReference);
    for (int step = 0; step < 200; ++step) {
        const std::array<uint8_t, 3> rgb = labToRgb(lab);
        if (colorDifference(rgb, kSkinReference) >= kMinSkinContrast)
            return rgb;
        if (lab[0] > 30) {
            lab[0] -= 1;
        } else {
            const double chroma = std::max(std::hypot(lab[1], lab[2]), 1.0);
            const double da = lab[1] - skin[1], db = lab[2] - skin[2];
            const double away = std::max(std::hypot(da, db), 1.0);
            lab[1] += 2 * (std::abs(chroma) > 1 ? da / away : 1);
            lab[2] += 2 * (std::abs(chroma) > 1 ? db / away : 0);
        }
    }
    return labToRgb(lab);
}

namespace {

// 24 hues in two shades: the candidates for segments the table does not name.
const std::vector<Rgb>& palette() {
    static const std::vector<Rgb> p = [] {
        std::vector<Rgb> out;
        for (int i = 0; i < 24; ++i) {
            out.push_back(fromHsv(i * 15.0, 0.65, 0.92));
            out.push_back(fromHsv(i * 15.0 + 7.5, 0.8, 0.68));
        }
        return out;
    }();
    return p;
}

}  // namespace

std::optional<std::string> anatomicalName(const std::string& name) {
    std::vector<std::string> w = words(name);
    if (w.empty())
        return std::nullopt;
    const auto& t = table();
    if (const auto it = t.find(joined(w)); it != t.end())
        return it->first;
    // The side moved to where TotalSegmentator puts it ("left kidney" -> "kidney_left"), then
    // the structure without its side.
    std::vector<std::string> rest;
    std::string side;
    for (const std::string& x : w) {
        if (x == "left" || x == "right")
            side = x;
        else
            rest.push_back(x);
    }
    if (side.empty() || rest.empty())
        return std::nullopt;
    std::vector<std::string> sided = rest;
    sided.push_back(side);
    if (const auto it = t.find(joined(sided)); it != t.end())
        return it->first;
    if (const auto it = t.find(joined(rest)); it != t.end())
        return it->first;
    return std::nullopt;
}

std::string structureKey(const std::string& name) {
    return joined(words(name));
}

std::optional<Rgb> anatomicalColor(const std::string& name) {
    const std::optional<std::string> known = anatomicalName(name);
    if (!known)
        return std::nullopt;
    return table().at(*known);
}

std::vector<std::vector<std::size_t>> touchingSegments(const LabelMap& map) {
    std::vector<int> index(65536, -1);
    for (std::size_t i = 0; i < map.segments.size(); ++i)
        index[std::size_t(map.segments[i].value)] = int(i);
    const std::size_t n = map.segments.size();
    std::vector<bool> touch(n * n, false);
    const std::size_t nx = std::size_t(map.grid.dims[0]), ny = std::size_t(map.grid.dims[1]),
                      nz = std::size_t(map.grid.dims[2]);
    if (map.labels.size() != nx * ny * nz)
        return std::vector<std::vector<std::size_t>>(n);
    auto pair = [&](uint16_t a, uint16_t b) {
        if (a == b || a == 0 || b == 0)
            return;
        const int ia = index[a], ib = index[b];
        if (ia >= 0 && ib >= 0)
            touch[std::size_t(ia) * n + std::size_t(ib)] =
                touch[std::size_t(ib) * n + std::size_t(ia)] = true;
    };
    const std::vector<uint16_t>& l = map.labels;
    for (std::size_t k = 0; k < nz; ++k)
        for (std::size_t j = 0; j < ny; ++j)
            for (std::size_t i = 0; i < nx; ++i) {
                const std::size_t at = (k * ny + j) * nx + i;
                const uint16_t v = l[at];
                if (i + 1 < nx)
                    pair(v, l[at + 1]);
                if (j + 1 < ny)
                    pair(v, l[at + nx]);
                if (k + 1 < nz)
                    pair(v, l[at + nx * ny]);
            }
    std::vector<std::vector<std::size_t>> out(n);
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = 0; b < n; ++b)
            if (touch[a * n + b])
                out[a].push_back(b);
    return out;
}

void applyDefaultColors(LabelMap& map) {
    std::vector<bool> done(map.segments.size(), false);
    bool anyLeft = false;
    for (std::size_t i = 0; i < map.segments.size(); ++i) {
        Segment& s = map.segments[i];
        if (s.colorGiven) {
            done[i] = true;
        } else if (const auto c = anatomicalColor(s.name)) {
            s.color = apartFromSkin(*c);
            done[i] = true;
        } else {
            anyLeft = true;
        }
    }
    if (!anyLeft)
        return;
    const std::vector<std::vector<std::size_t>> touching = touchingSegments(map);
    std::vector<int> uses(palette().size(), 0);
    for (std::size_t i = 0; i < map.segments.size(); ++i) {
        if (done[i])
            continue;
        std::vector<std::size_t> near = touching[i];
        if (i > 0)
            near.push_back(i - 1);
        if (i + 1 < map.segments.size() && done[i + 1])
            near.push_back(i + 1);
        // Of the palette colours far from those near it (within 70 % of the farthest), the one
        // used least so far, so that a map of many segments gets many hues; ties go to the one the
        // label value points at.
        const std::vector<Rgb>& p = palette();
        std::vector<double> d(p.size(), 1e9);
        for (std::size_t c = 0; c < p.size(); ++c)
            for (std::size_t j : near)
                if (done[j])
                    d[c] = std::min(d[c], distance(p[c], map.segments[j].color));
        const double farthest = *std::max_element(d.begin(), d.end());
        const std::size_t preferred = std::size_t(map.segments[i].value * 7) % p.size();
        std::size_t best = preferred;
        int bestUses = std::numeric_limits<int>::max();
        for (std::size_t k = 0; k < p.size(); ++k) {
            const std::size_t c = (preferred + k) % p.size();
            if (d[c] >= 0.7 * farthest && uses[c] < bestUses) {
                best = c;
                bestUses = uses[c];
            }
        }
        ++uses[best];
        map.segments[i].color = p[best];
        done[i] = true;
    }
}

void applySegmentStyles(LabelMap& map, const std::vector<Segment>& styles) {
    for (const Segment& style : styles)
        for (Segment& s : map.segments)
            if (s.value == style.value) {
                s.name = style.name;
                s.color = style.color;
                s.colorGiven = true;
                s.opacity = style.opacity;
            }
}

}  // namespace clearview::app
