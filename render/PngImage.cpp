#include "render/PngImage.h"

#include <png.h>

#include <cstring>

#include "core/Error.h"

namespace clearview::render {

RgbaImage decodePng(const unsigned char* data, std::size_t size, const std::string& what) {
    png_image img;
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&img, data, size))
        throw InputError(what + ": not a readable PNG image (" + img.message + ")");
    img.format = PNG_FORMAT_RGBA;
    RgbaImage out;
    out.width = int(img.width);
    out.height = int(img.height);
    out.pixels.resize(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, out.pixels.data(), 0, nullptr)) {
        const std::string msg = img.message;
        png_image_free(&img);
        throw InputError(what + ": damaged PNG image (" + msg + ")");
    }
    return out;
}

}  // namespace clearview::render
