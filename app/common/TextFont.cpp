#include "app/common/TextFont.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

#include "core/Error.h"

namespace clearview::app {

namespace {

constexpr const char* kDebianFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

// UTF-8 to code points; a byte that starts no valid sequence stands for itself (Latin-1).
std::vector<char32_t> codePoints(const std::string& s) {
    std::vector<char32_t> out;
    for (std::size_t i = 0; i < s.size();) {
        const auto b = static_cast<unsigned char>(s[i]);
        const int n = b < 0x80         ? 0
                      : (b >> 5) == 6  ? 1
                      : (b >> 4) == 14 ? 2
                      : (b >> 3) == 30 ? 3
                                       : -1;
        bool ok = n >= 0 && i + std::size_t(n) < s.size();
        char32_t cp = n <= 0 ? b : char32_t(b & (0x3F >> n));
        for (int k = 1; ok && k <= n; ++k) {
            const auto c = static_cast<unsigned char>(s[i + std::size_t(k)]);
            ok = (c & 0xC0) == 0x80;
            cp = (cp << 6) | (c & 0x3F);
        }
        if (!ok) {
            out.push_back(b);
            ++i;
        } else {
            out.push_back(cp);
            i += std::size_t(n) + 1;
        }
    }
    return out;
}

void blend(uint8_t* p, std::array<uint8_t, 3> color, double a) {
    if (a <= 0)
        return;
    // Over whatever is there; the result is opaque where text lies (a burnt-in label).
    const double under = p[3] / 255.0;
    for (int c = 0; c < 3; ++c)
        p[c] = uint8_t(std::lround(color[std::size_t(c)] * a + p[c] * under * (1 - a)));
    p[3] = uint8_t(std::lround(255 * (a + under * (1 - a))));
}

// Loads each glyph of `text` (FreeType `flags`), kerned, and calls each(slot, pen) with the pen's
// position before it (26.6 pixels); returns the advance of the whole string (26.6).
template <class Each>
long layOut(FT_Face f, const std::string& text, FT_Int32 flags, const Each& each) {
    long pen = 0;
    FT_UInt previous = 0;
    for (char32_t cp : codePoints(text)) {
        const FT_UInt index = FT_Get_Char_Index(f, cp);
        if (previous && index && FT_HAS_KERNING(f)) {
            FT_Vector k;
            FT_Get_Kerning(f, previous, index, FT_KERNING_DEFAULT, &k);
            pen += k.x;
        }
        previous = index;
        if (FT_Load_Glyph(f, index, flags) != 0)
            continue;
        each(f->glyph, pen);
        pen += f->glyph->advance.x;
    }
    return pen;
}

}  // namespace

std::string annotationFontPath() {
    const char* env = std::getenv("CLEARVIEW_FONT");
    return env && *env ? env : kDebianFont;
}

struct TextFont::Face {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    int size = 0;
    ~Face() {
        if (face)
            FT_Done_Face(face);
        if (library)
            FT_Done_FreeType(library);
    }
    void setSize(int px) {
        if (px != size) {
            FT_Set_Pixel_Sizes(face, 0, FT_UInt(std::max(px, 1)));
            size = px;
        }
    }
};

TextFont::TextFont() : face_(std::make_unique<Face>()) {
    const std::string path = annotationFontPath();
    if (FT_Init_FreeType(&face_->library) != 0)
        throw OutputError("cannot start FreeType to draw the annotations");
    if (FT_New_Face(face_->library, path.c_str(), 0, &face_->face) != 0)
        throw OutputError(path +
                          ": cannot read the annotation font (DejaVu Sans, Debian package "
                          "fonts-dejavu-core; or set CLEARVIEW_FONT to a TrueType file)");
}

TextFont::~TextFont() = default;

TextFont::Extent TextFont::measure(const std::string& text, int pixelHeight) {
    face_->setSize(pixelHeight);
    FT_Face f = face_->face;
    Extent e;
    e.ascent = int(f->size->metrics.ascender >> 6);
    e.descent = int(-(f->size->metrics.descender >> 6));
    const long pen = layOut(f, text, FT_LOAD_DEFAULT, [](FT_GlyphSlot, long) {});
    e.width = int((pen + 63) >> 6);
    return e;
}

void TextFont::draw(render::RgbaImage& im, const std::string& text, int x, int baseline,
                    int pixelHeight, std::array<uint8_t, 3> color, int outlinePx) {
    const Extent e = measure(text, pixelHeight);
    FT_Face f = face_->face;
    // The string's coverage in a buffer with room for the outline, then the outline (the
    // coverage dilated by a disc) and the glyphs blended over the image.
    const int pad = std::max(outlinePx, 0) + 2;
    const int bw = e.width + 2 * pad + pixelHeight / 4, bh = e.ascent + e.descent + 2 * pad;
    std::vector<float> cover(std::size_t(bw) * std::size_t(bh), 0.0f);
    layOut(f, text, FT_LOAD_RENDER, [&](FT_GlyphSlot g, long pen) {
        const FT_Bitmap& b = g->bitmap;
        const int ox = pad + int(pen >> 6) + g->bitmap_left, oy = pad + e.ascent - g->bitmap_top;
        for (unsigned r = 0; r < b.rows; ++r)
            for (unsigned c = 0; c < b.width; ++c) {
                const int bx = ox + int(c), by = oy + int(r);
                if (bx < 0 || by < 0 || bx >= bw || by >= bh)
                    continue;
                float& v = cover[std::size_t(by) * std::size_t(bw) + std::size_t(bx)];
                v = std::max(v, b.buffer[r * unsigned(std::abs(b.pitch)) + c] / 255.0f);
            }
    });
    const int x0 = x - pad, y0 = baseline - e.ascent - pad;
    auto paint = [&](const std::vector<float>& a, std::array<uint8_t, 3> rgb) {
        for (int by = 0; by < bh; ++by)
            for (int bx = 0; bx < bw; ++bx) {
                const int px = x0 + bx, py = y0 + by;
                if (px < 0 || py < 0 || px >= im.width || py >= im.height)
                    continue;
                blend(im.at(px, py), rgb, a[std::size_t(by) * std::size_t(bw) + std::size_t(bx)]);
            }
    };
    if (outlinePx > 0) {
        // Each covered pixel spreads its coverage over a soft disc (the rim's weight falls off
        // within a pixel), the halo keeping the largest: the disc's weights are worked out once,
        // and the empty pixels around the glyphs spread nothing.
        const int side = 2 * outlinePx + 1;
        const double r = outlinePx + 0.5;
        std::vector<float> disc(std::size_t(side) * std::size_t(side));
        for (int dy = -outlinePx; dy <= outlinePx; ++dy)
            for (int dx = -outlinePx; dx <= outlinePx; ++dx)
                disc[std::size_t(dy + outlinePx) * std::size_t(side) +
                     std::size_t(dx + outlinePx)] =
                    float(std::clamp(r - std::hypot(dx, dy), 0.0, 1.0));
        std::vector<float> halo(cover.size(), 0.0f);
        for (int sy = 0; sy < bh; ++sy)
            for (int sx = 0; sx < bw; ++sx) {
                const float c = cover[std::size_t(sy) * std::size_t(bw) + std::size_t(sx)];
                if (c <= 0)
                    continue;
                for (int dy = std::max(-outlinePx, -sy); dy <= std::min(outlinePx, bh - 1 - sy);
                     ++dy) {
                    const float* w = &disc[std::size_t(dy + outlinePx) * std::size_t(side) +
                                           std::size_t(outlinePx)];
                    float* h = &halo[std::size_t(sy + dy) * std::size_t(bw) + std::size_t(sx)];
                    for (int dx = std::max(-outlinePx, -sx); dx <= std::min(outlinePx, bw - 1 - sx);
                         ++dx)
                        h[dx] = std::max(h[dx], w[dx] * c);
                }
            }
        for (float& h : halo)
            h *= 0.85f;
        paint(halo, {0, 0, 0});
    }
    paint(cover, color);
}

void shadeRect(render::RgbaImage& im, int x, int y, int w, int h, std::array<uint8_t, 3> color,
               double opacity) {
    for (int py = std::max(y, 0); py < std::min(y + h, im.height); ++py)
        for (int px = std::max(x, 0); px < std::min(x + w, im.width); ++px)
            blend(im.at(px, py), color, opacity);
}

}  // namespace clearview::app
