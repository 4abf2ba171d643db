#include "app/common/Annotations.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>

namespace cv::app {

namespace {

// 5 x 7 glyphs, one byte a row, bit 4 the leftmost column.
struct Glyph {
    char c;
    uint8_t rows[7];
};
constexpr Glyph kFont[] = {
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1E}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'m', {0x00, 0x00, 0x1A, 0x15, 0x15, 0x15, 0x15}},
    {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}},
    {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
    {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
    {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
    {'/', {0x01, 0x01, 0x02, 0x04, 0x08, 0x10, 0x10}},
    {' ', {0, 0, 0, 0, 0, 0, 0}},
};

const Glyph* glyph(char c) {
    if (c != 'm')
        c = char(std::toupper(static_cast<unsigned char>(c)));
    for (const Glyph& g : kFont)
        if (g.c == c)
            return &g;
    return nullptr;  // drawn as a space
}

void setPixel(render::RgbaImage& im, int x, int y, uint8_t r, uint8_t g, uint8_t b) {
    if (x < 0 || y < 0 || x >= im.width || y >= im.height)
        return;
    uint8_t* p = im.at(x, y);
    p[0] = r;
    p[1] = g;
    p[2] = b;
    p[3] = 255;
}

void fillRect(render::RgbaImage& im, int x0, int y0, int w, int h, uint8_t v) {
    for (int y = y0; y < y0 + h; ++y)
        for (int x = x0; x < x0 + w; ++x)
            setPixel(im, x, y, v, v, v);
}

// Text with its top-left corner at (x, y), `scale` image pixels per font pixel, white on black.
int textWidth(const std::string& s, int scale) {
    return int(s.size()) * 6 * scale - scale;
}

void drawText(render::RgbaImage& im, const std::string& s, int x, int y, int scale) {
    for (int pass = 0; pass < 2; ++pass)  // an outline first, then the white glyphs
        for (std::size_t i = 0; i < s.size(); ++i) {
            const Glyph* g = glyph(s[i]);
            if (!g)
                continue;
            const int gx = x + int(i) * 6 * scale;
            for (int row = 0; row < 7; ++row)
                for (int col = 0; col < 5; ++col) {
                    if (!(g->rows[row] & (0x10 >> col)))
                        continue;
                    if (pass == 0)
                        fillRect(im, gx + col * scale - scale / 2 - 1,
                                 y + row * scale - scale / 2 - 1, scale * 2 + 2, scale * 2 + 2, 0);
                    else
                        fillRect(im, gx + col * scale, y + row * scale, scale, scale, 255);
                }
        }
}

std::string letterOf(Vec3 d) {
    int axis = 0;
    for (int a = 1; a < 3; ++a)
        if (std::abs(d[a]) > std::abs(d[axis]))
            axis = a;
    static const char* positive[] = {"L", "P", "S"};
    static const char* negative[] = {"R", "A", "I"};
    return d[axis] >= 0 ? positive[axis] : negative[axis];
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

void burnAnnotations(render::RgbaImage& im, const render::CameraFrame& camera,
                     const render::ViewSettings& view, const Volume& volume,
                     const AnnotationOptions& o) {
    const int scale = std::max(1, std::min(im.width, im.height) / 250);
    const int margin = 4 * scale, lineH = 7 * scale;
    if (o.orientation) {
        const auto l = edgeLetters(camera);
        drawText(im, l[0], margin, (im.height - lineH) / 2, scale);
        drawText(im, l[1], im.width - margin - textWidth(l[1], scale), (im.height - lineH) / 2,
                 scale);
        drawText(im, l[2], (im.width - textWidth(l[2], scale)) / 2, margin, scale);
        drawText(im, l[3], (im.width - textWidth(l[3], scale)) / 2, im.height - margin - lineH,
                 scale);
    }
    if (o.scaleBar) {
        // True at the hotspot's depth, else at the volume's centre.
        const double mmPerPixel = camera.mmPerPixelAt(
            view.hasFocusPoint ? view.focusPoint : volume.grid.centerLps(), im.height);
        if (mmPerPixel > 0) {
            const double mm = scaleBarMm(mmPerPixel, im.width);
            const int length = int(std::lround(mm / mmPerPixel));
            const int y = im.height - margin - lineH - 3 * scale;
            fillRect(im, margin - 1, y - 1, length + 2, scale + 2, 0);
            fillRect(im, margin, y, length, scale, 255);
            for (int end : {margin, margin + length - scale}) {  // end ticks
                fillRect(im, end - 1, y - 2 * scale - 1, scale + 2, 3 * scale + 2, 0);
                fillRect(im, end, y - 2 * scale, scale, 3 * scale, 255);
            }
            char label[32];
            std::snprintf(label, sizeof label, "%g mm", mm);
            drawText(im, label, margin, y + 2 * scale, scale);
        }
    }
    if (o.patientId && !volume.study.patientId.empty())
        drawText(im, "ID " + volume.study.patientId, margin, margin, scale);
}

}  // namespace cv::app
