#include "app/common/PngFile.h"

#include <png.h>

#include <csetjmp>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>

#include "core/AtomicFile.h"
#include "core/Error.h"

namespace clearview::app {

render::RgbaImage readPng(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw InputError(path + ": cannot open the file");
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return render::decodePng(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                             path);
}

namespace {

// libpng reports an error by a long jump back here; nothing with a destructor lives in this frame.
bool encodeRows(png_structp png, png_infop info, const render::RgbaImage& image) {
    if (setjmp(png_jmpbuf(png)))
        return false;
    png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8,
                 PNG_COLOR_TYPE_RGB_ALPHA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    // One pass at zlib level 3 with the Up filter: about 7x faster than libpng's default (level
    // 6, every filter tried, which the simplified API ran twice) for files about 1.2x larger.
    png_set_compression_level(png, 3);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y)
        png_write_row(png, image.at(0, y));
    png_write_end(png, info);
    return true;
}

}  // namespace

void writePng(const std::string& path, const render::RgbaImage& image) {
    struct Output {
        std::string bytes;
        std::string error;
    } out;
    png_structp png = png_create_write_struct(
        PNG_LIBPNG_VER_STRING, &out,
        [](png_structp p, png_const_charp message) {
            static_cast<Output*>(png_get_error_ptr(p))->error = message;
            png_longjmp(p, 1);
        },
        [](png_structp, png_const_charp) {});
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        throw OutputError(path + ": cannot encode the PNG (out of memory)");
    }
    png_set_write_fn(
        png, &out,
        [](png_structp p, png_bytep data, png_size_t size) {
            Output& o = *static_cast<Output*>(png_get_io_ptr(p));
            bool full = false;  // png_error jumps: not from inside the handler
            try {
                o.bytes.append(reinterpret_cast<const char*>(data), size);
            } catch (const std::bad_alloc&) {
                full = true;
            }
            if (full)
                png_error(p, "out of memory");
        },
        nullptr);
    const bool ok =
        image.width > 0 && image.height > 0 &&
        image.pixels.size() == std::size_t(image.width) * std::size_t(image.height) * 4 &&
        encodeRows(png, info, image);
    png_destroy_write_struct(&png, &info);
    if (!ok)
        throw OutputError(path + ": cannot encode the PNG (" +
                          (out.error.empty() ? "an empty image" : out.error) + ")");
    writeFileAtomic(path, out.bytes);
}

}  // namespace clearview::app
