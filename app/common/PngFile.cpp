#include "app/common/PngFile.h"

#include <png.h>

#include <cstring>
#include <fstream>
#include <iterator>

#include "io/data/AtomicFile.h"
#include "io/data/Error.h"

namespace cv::app {

render::RgbaImage readPng(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw InputError(path + ": cannot open the file");
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return render::decodePng(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                             path);
}

void writePng(const std::string& path, const render::RgbaImage& image) {
    png_image img;
    std::memset(&img, 0, sizeof img);
    img.version = PNG_IMAGE_VERSION;
    img.width = png_uint_32(image.width);
    img.height = png_uint_32(image.height);
    img.format = PNG_FORMAT_RGBA;
    png_alloc_size_t size = 0;
    if (!png_image_write_to_memory(&img, nullptr, &size, 0, image.pixels.data(), 0, nullptr))
        throw OutputError(path + ": cannot encode the PNG (" + img.message + ")");
    std::string buffer(size, '\0');
    if (!png_image_write_to_memory(&img, buffer.data(), &size, 0, image.pixels.data(), 0, nullptr))
        throw OutputError(path + ": cannot encode the PNG (" + img.message + ")");
    buffer.resize(size);
    writeFileAtomic(path, buffer);
}

}  // namespace cv::app
