#include "app/common/Annotations.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "app/common/TextFont.h"
#include "core/Text.h"
#include "io/SecondaryCapture.h"
#include "io/SeriesSummary.h"
#include "segmentation/LabelOps.h"

namespace clearview::app {

namespace {

constexpr std::array<uint8_t, 3> kWhite{255, 255, 255}, kBlack{0, 0, 0};

std::string letterOf(Vec3 d) {
    // Between two axes (a turn of 45 degrees) the first of L/R, A/P, S/I wins, whatever the
    // rounding of the camera's vectors: +45 and -45 degrees read alike (docs/CLI.md, Movies).
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(d[a]) > std::abs(d[axis]) + 1e-6)
            axis = a;
    static const char* positive[] = {"L", "P", "S"};
    static const char* negative[] = {"R", "A", "I"};
    return d[axis] >= 0 ? positive[axis] : negative[axis];
}

// Rounding noise of a projection (1e-17 mm) is written as 0.
std::string number(double v) {
    return formatNumber(std::abs(v) < 1e-9 ? 0.0 : v);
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

using Rgb = std::array<uint8_t, 3>;

// The header's or the legend's lines as drawn: wrapped, each with a colour swatch or none.
struct TextBlock {
    std::vector<std::string> lines;
    std::vector<std::optional<Rgb>> swatches;
    int width = 0, height = 0;  // with the panel's padding
};

struct BlockMetrics {
    int px = 0, lineH = 0, ascent = 0, pad = 0, swatch = 0;  // swatch: its width and the gap
};

BlockMetrics blockMetrics(TextFont& font, const AnnotationSizes& z) {
    const TextFont::Extent e = font.measure("Ag", z.textPx);
    return {z.textPx, int(std::lround((e.ascent + e.descent) * 1.1)), e.ascent,
            std::max(3, z.textPx / 3), z.textPx + std::max(3, z.textPx / 3)};
}

TextBlock makeBlock(TextFont& font, const BlockMetrics& t, const std::vector<std::string>& rows,
                    const std::vector<std::optional<Rgb>>& swatches, int maxWidth) {
    TextBlock b;
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const bool swatch = r < swatches.size() && swatches[r];
        const int indent = swatch ? t.swatch : 0;
        bool first = true;
        for (std::string& w : wrap(font, rows[r], t.px, maxWidth - 2 * t.pad - indent)) {
            b.width = std::max(b.width, font.measure(w, t.px).width + indent);
            b.lines.push_back(std::move(w));
            b.swatches.push_back(first && swatch ? swatches[r] : std::nullopt);
            first = false;
        }
    }
    b.width += 2 * t.pad;
    b.height = int(b.lines.size()) * t.lineH + 2 * t.pad;
    return b;
}

std::string volumeText(double ml) {
    char s[32];
    std::snprintf(s, sizeof s,
                  ml >= 100 ? "%.0f\u00a0mL"
                  : ml >= 1 ? "%.1f\u00a0mL"
                            : "%.2f\u00a0mL",
                  ml);
    return s;
}

// The header's and legend's blocks and where they go (reportLayout()).
struct ReportPlan {
    ReportLayout layout;
    TextBlock header, legend;
};

ReportPlan planReport(TextFont& font, const render::RgbaImage& im, const render::ViewSettings& view,
                      const Volume& volume, const AnnotationOptions& o) {
    ReportPlan plan;
    const std::vector<std::string> headerRows = headerLines(view, volume, o);
    std::vector<std::string> legendRows;
    std::vector<std::optional<Rgb>> legendSwatches;
    for (const LegendEntry& e : o.legend) {
        // No-break spaces: a row wraps between words of its name, never inside "· 12.5 mL".
        legendRows.push_back(e.name + "\u00a0\u00b7\u00a0" + volumeText(e.volumeMl));
        Rgb c{};
        for (int i = 0; i < 3; ++i)
            c[std::size_t(i)] =
                uint8_t(std::lround(std::clamp(e.color[std::size_t(i)], 0.0f, 1.0f) * 255));
        legendSwatches.emplace_back(c);
    }
    if (headerRows.empty() && legendRows.empty())
        return plan;
    const AnnotationSizes z = annotationSizes(im.height);
    const BlockMetrics t = blockMetrics(font, z);
    const int m = z.marginPx, w = im.width, h = im.height;
    const int narrowest = 8 * t.px;  // a block narrower than 8 em would wrap word by word
    // The room beside what was drawn, clear of the edge letters (a letter is at most letterPx
    // wide, the side letters stand at mid height) and of the scale bar at the bottom left.
    const PixelBox body = drawnBounds(im, view);
    const int aboveSideLetters = h / 2 - z.letterPx - m;
    struct Room {
        PixelBox box;
        bool right;  // blocks sit at its right edge
    };
    std::vector<Room> rooms;
    if (body.empty()) {
        rooms.push_back({{m, m, w / 2 - z.letterPx - m, aboveSideLetters}, false});
    } else {
        // The top left first, where a reader looks for the header, then the right.
        rooms.push_back({{m, m, body.x0 - m, aboveSideLetters}, false});
        rooms.push_back({{m, m, w / 2 - z.letterPx - m, body.y0 - m}, false});
        rooms.push_back({{body.x1 + m, m, w - m, aboveSideLetters}, true});
        rooms.push_back({{w / 2 + z.letterPx + m, m, w - m, body.y0 - m}, true});
        rooms.push_back({{w / 2 + z.letterPx + m, body.y1 + m, w - m, h - m}, true});
        // The whole height beside the body, inside the side letters, above the scale bar.
        rooms.push_back({{2 * m + z.letterPx, m, body.x0 - m, h - 2 * m - 3 * z.textPx}, false});
        rooms.push_back({{body.x1 + m, m, w - 2 * m - z.letterPx, h - m}, true});
    }
    // Never under the top or bottom letter, which stand in the middle of their edges.
    for (Room& r : rooms)
        if (r.box.x0 < w / 2 + z.letterPx && r.box.x1 > w / 2 - z.letterPx) {
            if (r.right)
                r.box.x0 = std::max(r.box.x0, w / 2 + z.letterPx + m);
            else
                r.box.x1 = std::min(r.box.x1, w / 2 - z.letterPx - m);
        }
    std::vector<PixelBox> placed;
    auto place = [&](const std::vector<std::string>& rows,
                     const std::vector<std::optional<Rgb>>& swatches, TextBlock& block,
                     PixelBox& at) {
        if (rows.empty() || o.stripPx > 0)
            return rows.empty();
        for (Room room : rooms) {
            for (const PixelBox& p : placed)  // below a block already there
                if (p.overlaps(room.box))
                    room.box.y0 = p.y1 + m;
            const int width =
                std::min(room.box.x1 - room.box.x0, std::max(narrowest, int(w * 0.45)));
            if (width < narrowest || room.box.empty())
                continue;
            TextBlock b = makeBlock(font, t, rows, swatches, width);
            if (b.height > room.box.y1 - room.box.y0 || b.width > width)
                continue;
            const int x = room.right ? room.box.x1 - b.width : room.box.x0;
            at = {x, room.box.y0, x + b.width, room.box.y0 + b.height};
            placed.push_back(at);
            block = std::move(b);
            return true;
        }
        return false;
    };
    const bool headerBeside = place(headerRows, {}, plan.header, plan.layout.header);
    const bool legendBeside = place(legendRows, legendSwatches, plan.legend, plan.layout.legend);
    // What found no room goes into a strip above the image, one block below the other.
    int strip = 0;
    auto stack = [&](const std::vector<std::string>& rows,
                     const std::vector<std::optional<Rgb>>& swatches, TextBlock& block,
                     PixelBox& at) {
        block = makeBlock(font, t, rows, swatches, w - 2 * m);
        at = {m, strip + m, m + block.width, strip + m + block.height};
        strip = at.y1;
    };
    if (!headerBeside)
        stack(headerRows, {}, plan.header, plan.layout.header);
    if (!legendBeside)
        stack(legendRows, legendSwatches, plan.legend, plan.layout.legend);
    if (strip > 0) {
        strip += m;
        strip += strip % 2;  // even, as a movie's frames need
        if (o.stripPx > 0)
            strip = o.stripPx;
        for (auto [box, beside] : {std::pair{&plan.layout.header, headerBeside},
                                   std::pair{&plan.layout.legend, legendBeside}}) {
            if (box->empty())
                continue;
            if (beside) {
                box->y0 += strip;
                box->y1 += strip;
            } else if (box->y0 >= strip) {
                *box = {};  // beyond a strip of fixed height: not drawn
            }
        }
        plan.layout.stripPx = strip;
    }
    return plan;
}

void drawBlock(TextFont& font, render::RgbaImage& im, const TextBlock& b, const PixelBox& at,
               const BlockMetrics& t, int outline) {
    if (at.empty())
        return;
    shadeRect(im, at.x0, at.y0, b.width, std::min(b.height, im.height - at.y0), kBlack, 0.55);
    for (std::size_t i = 0; i < b.lines.size(); ++i) {
        const int top = at.y0 + t.pad + int(i) * t.lineH;
        if (top + t.lineH > im.height)
            break;
        int x = at.x0 + t.pad;
        if (b.swatches[i]) {
            const int side = t.px * 3 / 4;
            const int y = top + t.ascent - side;
            shadeRect(im, x - 1, y - 1, side + 2, side + 2, kWhite, 1.0);
            shadeRect(im, x, y, side, side, *b.swatches[i], 1.0);
            x += t.swatch;
        } else if (std::any_of(b.swatches.begin(), b.swatches.end(),
                               [](const auto& c) { return c.has_value(); })) {
            x += t.swatch;  // a legend row's continuation lines up with its name
        }
        font.draw(im, b.lines[i], x, top + t.ascent, t.px, kWhite, outline);
    }
}

}  // namespace

PixelBox drawnBounds(const render::RgbaImage& im, const render::ViewSettings& view) {
    Rgb bg{};
    for (int c = 0; c < 3; ++c)
        bg[std::size_t(c)] =
            uint8_t(std::lround(std::clamp(view.background[std::size_t(c)], 0.0f, 1.0f) * 255));
    PixelBox b{im.width, im.height, 0, 0};
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x) {
            const uint8_t* p = im.at(x, y);
            const bool drawn = view.transparentBackground
                                   ? p[3] > 0
                                   : std::abs(p[0] - bg[0]) > 2 || std::abs(p[1] - bg[1]) > 2 ||
                                         std::abs(p[2] - bg[2]) > 2;
            if (drawn) {
                b.x0 = std::min(b.x0, x);
                b.y0 = std::min(b.y0, y);
                b.x1 = std::max(b.x1, x + 1);
                b.y1 = std::max(b.y1, y + 1);
            }
        }
    return b.empty() ? PixelBox{} : b;
}

ReportLayout reportLayout(const render::RgbaImage& image, const render::ViewSettings& view,
                          const Volume& volume, const AnnotationOptions& options) {
    TextFont font;
    return planReport(font, image, view, volume, options).layout;
}

std::vector<LegendEntry> legendEntries(const render::ViewSettings& view, const LabelMap& labels) {
    const Vec3 d = labels.grid.spacing;
    const double voxelMl = d.x * d.y * d.z / 1000;
    const std::vector<seg::SegmentStats> stats = seg::segmentStats(labels);
    std::vector<LegendEntry> out;
    for (const render::Layer& l : view.layers) {
        if (!l.visible || l.role != render::LayerRole::Focus ||
            l.source != render::LayerSource::Segment || l.segments.empty())
            continue;
        std::size_t voxels = 0;
        for (const seg::SegmentStats& st : stats)
            if (std::find(l.segments.begin(), l.segments.end(), st.value) != l.segments.end())
                voxels += st.voxels;
        const std::string name = describeLayer(l, "");
        out.push_back({l.color, name.substr(0, name.rfind(" (")), double(voxels) * voxelMl});
    }
    return out;
}

int orbitStripPx(int width, int height, const render::ViewSettings& view, const Volume& volume,
                 const AnnotationOptions& options, int frames) {
    if (!options.header && !options.patientId && options.legend.empty())
        return 0;
    // Every frame's header (its view line turns with the camera), in a strip whatever the picture.
    TextFont font;
    const render::RgbaImage blank{width, height,
                                  std::vector<uint8_t>(std::size_t(width) * height * 4)};
    AnnotationOptions strip = options;
    strip.stripPx = 0;
    int most = 0;
    for (int i = 0; i < frames; ++i) {
        render::ViewSettings s = view;
        s.camera.azimuthDeg += 360.0 * i / frames;
        // A picture filling the frame: no room beside it, the strip as it would be.
        render::RgbaImage full = blank;
        for (std::size_t n = 3; n < full.pixels.size(); n += 4)
            full.pixels[n] = 255, full.pixels[n - 3] = 255;
        most = std::max(most, planReport(font, full, s, volume, strip).layout.stripPx);
    }
    return most;
}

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
        lines.emplace_back("values are not Hounsfield units: levels fitted to them");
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
        lines.emplace_back("cut away in front of the hotspot");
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
        if (st.seriesNumber)
            series += " " + io::seriesNumberText(st.seriesNumber);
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
        lines.emplace_back("Hotspot: none (the context is opaque)");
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
    // Where the header and legend go is read off the picture before anything is drawn on it.
    const ReportPlan plan = planReport(font, im, view, volume, o);
    const int top = plan.layout.stripPx;  // the picture's first row
    const int height = im.height;         // the picture's
    if (top > 0) {
        render::RgbaImage grown{
            im.width, im.height + top,
            std::vector<uint8_t>(std::size_t(im.width) * (im.height + top) * 4)};
        for (int x = 0; x < im.width; ++x)
            for (int y = 0; y < top; ++y) {
                uint8_t* p = grown.at(x, y);
                for (int c = 0; c < 3; ++c)
                    p[c] = uint8_t(
                        std::lround(std::clamp(view.background[std::size_t(c)], 0.0f, 1.0f) * 255));
                p[3] = 255;
            }
        std::copy(im.pixels.begin(), im.pixels.end(),
                  grown.pixels.begin() + long(std::size_t(top) * im.width * 4));
        im = std::move(grown);
    }
    if (o.orientation && volume.orientationKnown) {  // never letters the file did not give
        const auto l = edgeLetters(camera);
        const int cap = int(std::lround(z.letterPx * 0.73));  // DejaVu's capital height
        const int midBaseline = top + (height + cap) / 2;
        font.draw(im, l[0], m, midBaseline, z.letterPx, kWhite, letterOutline);
        font.draw(im, l[1], im.width - m - font.measure(l[1], z.letterPx).width, midBaseline,
                  z.letterPx, kWhite, letterOutline);
        font.draw(im, l[2], (im.width - font.measure(l[2], z.letterPx).width) / 2, top + m + cap,
                  z.letterPx, kWhite, letterOutline);
        font.draw(im, l[3], (im.width - font.measure(l[3], z.letterPx).width) / 2, im.height - m,
                  z.letterPx, kWhite, letterOutline);
    }
    if (o.scaleBar) {
        const bool atHotspot = view.hasFocusPoint;
        const double mmPerPixel =
            camera.mmPerPixelAt(atHotspot ? view.focusPoint : volume.grid.centerLps(), height);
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
    // On darkened panels, so that they read over any background.
    const BlockMetrics t = blockMetrics(font, z);
    drawBlock(font, im, plan.header, plan.layout.header, t, std::max(1, textOutline / 2));
    drawBlock(font, im, plan.legend, plan.layout.legend, t, std::max(1, textOutline / 2));
}

}  // namespace clearview::app
