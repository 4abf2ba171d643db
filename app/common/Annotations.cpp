#include "app/common/Annotations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/common/TextFont.h"
#include "io/SecondaryCapture.h"

namespace clearview::app {

namespace {

constexpr std::array<uint8_t, 3> kWhite{255, 255, 255}, kBlack{0, 0, 0};

std::string letterOf(Vec3 d) {
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(d[a]) > std::abs(d[axis]))
            axis = a;
    static const char* positive[] = {"L", "P", "S"};
    static const char* negative[] = {"R", "A", "I"};
    return d[axis] >= 0 ? positive[axis] : negative[axis];
}

std::string number(double v) {
    char s[32];
    std::snprintf(s, sizeof s, "%g", std::abs(v) < 1e-9 ? 0.0 : v);
    return s;
}

// DICOM's PN "Family^Given^Middle^Prefix^Suffix" as a person reads it: "Family, Given Middle".
std::string personName(const std::string& pn) {
    std::vector<std::string> parts;
    std::stringstream ss(pn.substr(0, pn.find('=')));  // the alphabetic group only
    for (std::string p; std::getline(ss, p, '^');)
        parts.push_back(p);
    if (parts.size() <= 1)
        return pn;
    std::string out = parts[0], given;
    for (std::size_t i = 1; i < std::min<std::size_t>(parts.size(), 3); ++i)
        if (!parts[i].empty())
            given += (given.empty() ? "" : " ") + parts[i];
    return given.empty() ? out : out + ", " + given;
}

std::string dicomDate(const std::string& d) {  // YYYYMMDD -> YYYY-MM-DD
    if (d.size() == 8 && std::all_of(d.begin(), d.end(), ::isdigit))
        return d.substr(0, 4) + "-" + d.substr(4, 2) + "-" + d.substr(6, 2);
    return d;
}

std::string dicomTime(const std::string& t) {  // HHMMSS.frac -> HH:MM
    if (t.size() >= 4 && std::all_of(t.begin(), t.begin() + 4, ::isdigit))
        return t.substr(0, 2) + ":" + t.substr(2, 2);
    return t;
}

std::string describeLayer(const render::Layer& l, const std::string& unit) {
    std::string s;
    switch (l.source) {
        case render::LayerSource::Iso:
            s = "iso " + number(l.isoHu) + unit;
            break;
        case render::LayerSource::Segment:
            if (!l.name.empty())
                s = l.name;
            else {
                s = "segment";
                for (int v : l.segments)
                    s += " " + std::to_string(v);
            }
            break;
        case render::LayerSource::Volume:
            return "volume (" + l.transferFunction + ")";
        case render::LayerSource::Mesh:
            s = "mesh " + std::filesystem::path(l.meshPath).filename().string();
            break;
    }
    return s + " (" + std::string(render::toString(l.shader)) + ")";
}

// Words of `line` in lines no wider than `maxWidth` pixels; continuation lines indented.
std::vector<std::string> wrap(TextFont& font, const std::string& line, int px, int maxWidth) {
    std::vector<std::string> out;
    std::string current;
    std::stringstream ss(line);
    for (std::string word; ss >> word;) {
        const std::string tried = current.empty() ? word : current + " " + word;
        if (!current.empty() && font.measure(tried, px).width > maxWidth) {
            out.push_back(current);
            current = "    " + word;
        } else {
            current = tried;
        }
    }
    if (!current.empty())
        out.push_back(current);
    return out;
}

void solidRect(render::RgbaImage& im, int x, int y, int w, int h, int outline) {
    shadeRect(im, x - outline, y - outline, w + 2 * outline, h + 2 * outline, kBlack, 0.85);
    shadeRect(im, x, y, w, h, kWhite, 1.0);
}

}  // namespace

std::array<std::string, 4> edgeLetters(const render::CameraFrame& c) {
    return {letterOf(-c.right), letterOf(c.right), letterOf(c.up), letterOf(-c.up)};
}

double scaleBarMm(double mmPerPixel, int imageWidth) {
    const double target = mmPerPixel * imageWidth / 5;
    const double decade = std::pow(10.0, std::floor(std::log10(std::max(target, 1e-6))));
    double best = decade;
    for (double f : {1.0, 2.0, 5.0, 10.0})
        if (f * decade <= target * 1.5)
            best = f * decade;
    return best;
}

std::string scaleBarLabel(double mm, bool atHotspot) {
    return number(mm) + " mm " + (atHotspot ? "at the hotspot's depth" : "at the volume's centre");
}

AnnotationSizes annotationSizes(int height) {
    return {std::max(16, int(std::lround(height / 22.0))),
            std::max(12, int(std::lround(height / 50.0))), std::max(4, height / 60)};
}

std::vector<std::string> reconstructionLines(const render::ViewSettings& view,
                                             const Volume& volume) {
    std::vector<std::string> lines = volume.reconstructions;
    if (!volume.values.hounsfield &&
        (volume.study.modality.empty() || volume.study.modality == "CT"))
        lines.push_back("values are not Hounsfield units: levels fitted to them");
    auto mm = [](double v) { return number(std::round(v * 10) / 10); };
    if (view.cropLps) {
        const render::CropBox& b = *view.cropLps;
        lines.push_back("cropped to x " + mm(b.min.x) + ".." + mm(b.max.x) + ", y " + mm(b.min.y) +
                        ".." + mm(b.max.y) + ", z " + mm(b.min.z) + ".." + mm(b.max.z) +
                        " mm (LPS)");
    }
    if (!view.clipPlanes.empty())
        lines.push_back("cut by " + std::to_string(view.clipPlanes.size()) + " clip plane" +
                        (view.clipPlanes.size() > 1 ? "s" : ""));
    if (view.clipAtHotspot && view.hasFocusPoint)
        lines.push_back("cut away in front of the hotspot");
    return lines;
}

std::vector<std::string> headerLines(const render::ViewSettings& view, const Volume& volume,
                                     const AnnotationOptions& o) {
    const StudyInfo& st = volume.study;
    std::vector<std::string> lines;
    const std::string dot = " \u00b7 ";  // a middle dot between fields
    if (o.patientId && (!st.patientName.empty() || !st.patientId.empty())) {
        std::string p = "Patient: ";
        if (!st.patientName.empty())
            p += personName(st.patientName);
        if (!st.patientId.empty())
            p += (st.patientName.empty() ? "ID " : dot + "ID ") + st.patientId;
        lines.push_back(p);
    }
    if (!o.header)
        return lines;
    const io::SeriesHeader sh =
        st.files.empty() ? io::SeriesHeader{} : io::readSeriesHeader(st.files.front());
    std::vector<std::string> study;
    if (!st.modality.empty())
        study.push_back(st.modality);
    if (!st.studyDate.empty())
        study.push_back(dicomDate(st.studyDate) +
                        (sh.studyTime.empty() ? "" : " " + dicomTime(sh.studyTime)));
    if (!st.studyDescription.empty())
        study.push_back("Study: " + st.studyDescription);
    if (!study.empty()) {
        std::string line = study[0];
        for (std::size_t i = 1; i < study.size(); ++i)
            line += dot + study[i];
        lines.push_back(line);
    }
    if (!st.files.empty()) {
        std::string series = "Series";
        if (!sh.seriesNumber.empty())
            series += " " + sh.seriesNumber;
        if (!st.seriesDescription.empty())
            series += ": " + st.seriesDescription;
        series += dot + std::to_string(st.slices) + " slices";
        lines.push_back(series);
    } else if (!st.sourcePath.empty()) {
        lines.push_back("Volume: " + std::filesystem::path(st.sourcePath).filename().string());
    }
    const std::string unit = showsHounsfield(volume) ? " HU" : "";
    std::string seen = std::string("View: ") + render::toString(view.camera.view);
    if (std::abs(view.camera.azimuthDeg) > 0.05 || std::abs(view.camera.elevationDeg) > 0.05)
        seen += ", turned " + number(std::round(view.camera.azimuthDeg * 10) / 10) +
                "\u00b0 about S, " + number(std::round(view.camera.elevationDeg * 10) / 10) +
                "\u00b0 up";
    lines.push_back(seen);
    for (render::LayerRole role : {render::LayerRole::Context, render::LayerRole::Focus}) {
        std::string names;
        for (const render::Layer& l : view.layers)
            if (l.visible && l.role == role)
                names += (names.empty() ? "" : "; ") + describeLayer(l, unit);
        if (!names.empty())
            lines.push_back((role == render::LayerRole::Context ? "Context: " : "Focus: ") + names);
    }
    if (view.hasFocusPoint)
        lines.push_back("Hotspot: radius " + number(std::round(view.radiusMm * 10) / 10) + " mm, " +
                        std::string(render::toString(view.hotspotShape)) + ", " +
                        std::string(render::toString(view.importance)) + " importance");
    else
        lines.push_back("Hotspot: none (the context is opaque)");
    lines.push_back("Window/level " + number(view.cutWindow) + "/" + number(view.cutLevel) + unit +
                    " (cut faces)");
    // What was assumed or reconstructed rather than read: never left for the reader to guess.
    for (const std::string& r : reconstructionLines(view, volume))
        lines.push_back(r);
    return lines;
}

void burnAnnotations(render::RgbaImage& im, const render::CameraFrame& camera,
                     const render::ViewSettings& view, const Volume& volume,
                     const AnnotationOptions& o) {
    if (!o.any() || im.width < 1 || im.height < 1)
        return;
    TextFont font;
    const AnnotationSizes z = annotationSizes(im.height);
    const int letterOutline = std::max(1, z.letterPx / 14);
    const int textOutline = std::max(1, z.textPx / 12);
    const int m = z.marginPx;
    if (o.orientation && volume.orientationKnown) {  // never letters the file did not give
        const auto l = edgeLetters(camera);
        const int cap = int(std::lround(z.letterPx * 0.73));  // DejaVu's capital height
        const int midBaseline = (im.height + cap) / 2;
        font.draw(im, l[0], m, midBaseline, z.letterPx, kWhite, letterOutline);
        font.draw(im, l[1], im.width - m - font.measure(l[1], z.letterPx).width, midBaseline,
                  z.letterPx, kWhite, letterOutline);
        font.draw(im, l[2], (im.width - font.measure(l[2], z.letterPx).width) / 2, m + cap,
                  z.letterPx, kWhite, letterOutline);
        font.draw(im, l[3], (im.width - font.measure(l[3], z.letterPx).width) / 2, im.height - m,
                  z.letterPx, kWhite, letterOutline);
    }
    if (o.scaleBar) {
        const bool atHotspot = view.hasFocusPoint;
        const double mmPerPixel =
            camera.mmPerPixelAt(atHotspot ? view.focusPoint : volume.grid.centerLps(), im.height);
        if (mmPerPixel > 0) {
            const double mm = scaleBarMm(mmPerPixel, im.width);
            const int length = int(std::lround(mm / mmPerPixel));
            const int thick = std::max(2, z.textPx / 6), tick = std::max(7, z.textPx * 3 / 4);
            const int x = m;
            const int y = im.height - m - thick;
            solidRect(im, x, y, length, thick, textOutline);
            solidRect(im, x, y - tick + thick, thick, tick, textOutline);
            solidRect(im, x + length - thick, y - tick + thick, thick, tick, textOutline);
            font.draw(im, scaleBarLabel(mm, atHotspot), x, y - tick - textOutline - thick, z.textPx,
                      kWhite, textOutline);
        }
    }
    const std::vector<std::string> header = headerLines(view, volume, o);
    if (!header.empty()) {
        // Left of the top edge's letter, on a darkened panel so that it reads over bright skin.
        const int maxWidth = std::max(z.textPx * 10, int(im.width * 0.45) - 2 * m);
        std::vector<std::string> lines;
        for (const std::string& h : header)
            for (std::string& w : wrap(font, h, z.textPx, maxWidth))
                lines.push_back(std::move(w));
        const TextFont::Extent e = font.measure("Ag", z.textPx);
        const int lineH = int(std::lround((e.ascent + e.descent) * 1.1));
        int width = 0;
        for (const std::string& l : lines)
            width = std::max(width, font.measure(l, z.textPx).width);
        const int pad = std::max(3, z.textPx / 3);
        shadeRect(im, m, m, width + 2 * pad, int(lines.size()) * lineH + 2 * pad, kBlack, 0.55);
        for (std::size_t i = 0; i < lines.size(); ++i)
            font.draw(im, lines[i], m + pad, m + pad + int(i) * lineH + e.ascent, z.textPx, kWhite,
                      std::max(1, textOutline / 2));
    }
}

}  // namespace clearview::app
