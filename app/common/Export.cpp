#include "app/common/Export.h"

#include <cmath>

#include "io/SecondaryCapture.h"
#include "io/data/Error.h"

namespace cv::app {

std::string exportSecondaryCapture(const std::string& path, const render::RgbaImage& image,
                                   const Study& study, const std::array<float, 3>& background,
                                   bool overwrite) {
    if (study.volume.study.files.empty())
        throw InputError(
            "a Secondary Capture is filed into the source study: open a DICOM series to export "
            "one");
    io::CaptureImage capture{image.width, image.height, {}};
    capture.rgb.reserve(std::size_t(image.width) * image.height * 3);
    for (std::size_t i = 0; i < image.pixels.size(); i += 4) {
        const double a = image.pixels[i + 3] / 255.0;
        for (int c = 0; c < 3; ++c)
            capture.rgb.push_back(uint8_t(
                std::lround(image.pixels[i + c] * a + background[std::size_t(c)] * 255 * (1 - a))));
    }
    return io::writeSecondaryCapture(path, capture, study.volume.study.files.front(), "ClearView",
                                     overwrite);
}

}  // namespace cv::app
