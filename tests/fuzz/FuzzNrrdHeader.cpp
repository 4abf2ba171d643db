// libFuzzer target: our NRRD header parser (also the geometry check before ITK reads a header,
// and the source of Slicer's segment fields). Any input must parse or throw clearview::InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.h"
#include "io/NrrdReader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    for (bool anyEncoding : {false, true}) {
        try {
            const clearview::io::NrrdHeader h =
                clearview::io::parseNrrdHeader(text, "fuzz.nhdr", anyEncoding);
            (void)h.bytesPerVoxel();
        } catch (const clearview::InputError&) {
        }
    }
    return 0;
}
