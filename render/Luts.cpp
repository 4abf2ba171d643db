#include "render/Luts.h"

#include "core/Error.h"
#include "render/Embedded.h"
#include "render/PngImage.h"

namespace clearview::render {

namespace {

Lut decodeLut(const char* path) {
    const embedded::File* f = embedded::resources().find(path);
    if (!f)
        throw Error(std::string("resource ") + path + " is missing from this build");
    const RgbaImage img = decodePng(f->data, f->size, path);
    if (img.width != 256 || img.height < 1)
        throw Error(std::string("resource ") + path + " must be a 256x1 image");
    Lut lut;
    for (int i = 0; i < 256; ++i)
        for (int c = 0; c < 3; ++c)
            lut.entries[i][c] = img.at(i, 0)[c];
    return lut;
}

}  // namespace

const Luts& defaultLuts() {
    static const Luts luts{decodeLut("luts/skin.png"), decodeLut("luts/bone.png")};
    return luts;
}

}  // namespace clearview::render
