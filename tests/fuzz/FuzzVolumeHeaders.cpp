// libFuzzer target: our NIfTI-1, MetaImage and VTK XML image header parsers (io/NiftiHeader.h,
// io/MetaImageHeader.h, io/VtiHeader.h) and, for images of at most 65536 values, the voxel decoder
// (io/VoxelData.h) on the input's own bytes: raw, zlib/gzip and base64 data, block headers, data
// that end early. Any input must parse and decode, or throw clearview::InputError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "core/Error.h"
#include "io/MetaImageHeader.h"
#include "io/NiftiHeader.h"
#include "io/VoxelData.h"
#include "io/VtiHeader.h"

namespace {

// Decodes small images from memory (every part pointed at the input itself).
void decodeSmall(clearview::io::VoxelData d, const std::shared_ptr<const std::string>& bytes) {
    if (d.values() == 0 || d.values() > 65536 || d.dims[0] == 0 || d.dims[1] == 0 || d.dims[2] == 0)
        return;
    for (clearview::io::VoxelPart& p : d.parts) {
        if (!p.bytes)
            p.bytes = bytes;
        p.file.clear();
    }
    std::vector<int16_t> out(d.values());
    clearview::io::Int16Converter convert(out);
    std::size_t seen = 0;
    clearview::io::decodeVoxels(d, "fuzz", [&](const double* v, std::size_t n, std::size_t first) {
        if (first != seen || first + n > out.size())
            std::abort();  // in order, never beyond the grid
        seen += n;
        convert(v, n, first);
    });
    if (seen != out.size())
        std::abort();
    (void)convert.finish("fuzz", d.dims);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const auto bytes =
        std::make_shared<const std::string>(reinterpret_cast<const char*>(data), size);
    try {
        const clearview::io::NiftiHeader h =
            clearview::io::parseNiftiHeader(*bytes, "fuzz.nii", false);
        (void)clearview::io::niftiPlacementDisagreementMm(h);
        decodeSmall(h.data, bytes);
    } catch (const clearview::InputError&) {
    }
    try {
        const clearview::io::MetaImageHeader h =
            clearview::io::parseMetaImageHeader(*bytes, "fuzz.mha");
        if (h.local)
            decodeSmall(h.data, bytes);
    } catch (const clearview::InputError&) {
    }
    try {
        const clearview::io::VtiHeader h = clearview::io::parseVtiHeader(*bytes, "fuzz.vti");
        const auto dims = h.dims();
        if (double(dims[0]) * double(dims[1]) * double(dims[2]) <= 65536)
            decodeSmall(clearview::io::vtiVoxelData(h, "fuzz.vti", bytes->size(), bytes), bytes);
    } catch (const clearview::InputError&) {
    }
    return 0;
}
