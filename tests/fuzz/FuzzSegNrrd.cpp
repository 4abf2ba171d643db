// libFuzzer target: a Slicer .seg.nrrd as our code reads it: the header (4-D layered ones too),
// its segment fields applied to a one-layer map, and a layered map built from the header's
// layers on a tiny grid filled from the remaining bytes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Error.h"
#include "io/NrrdReader.h"
#include "io/SlicerSegments.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    clearview::io::NrrdHeader h;
    try {
        h = clearview::io::parseNrrdHeader(text, "fuzz.seg.nrrd", true);
    } catch (const clearview::InputError&) {
        return 0;
    }
    // A one-layer map holding values 1..4.
    clearview::LabelMap one;
    one.grid.dims = {2, 2, 1};
    one.labels = {1, 2, 3, 4};
    for (int v = 1; v <= 4; ++v)
        one.segments.push_back(clearview::Segment{v, "label", clearview::labelColor(v)});
    try {
        clearview::io::applySlicerSegments(one, h.keyValues, "fuzz.seg.nrrd");
    } catch (const clearview::InputError&) {
    }
    // The header's layers (at most 8 here) over 4 voxels, values from the bytes.
    clearview::io::NrrdLabelLayers layers;
    layers.grid.dims = {2, 2, 1};
    layers.header = h;
    const std::size_t count = std::size_t(std::min(h.layers, 8));
    for (std::size_t l = 0; l < count; ++l) {
        std::vector<uint16_t> layer(4);
        for (std::size_t n = 0; n < 4; ++n) {
            const std::size_t at = (l * 4 + n) % size;
            layer[n] = uint16_t(data[at] % 5);
        }
        layers.layers.push_back(layer);
    }
    try {
        const clearview::LabelMap m =
            clearview::io::slicerLayeredMap(std::move(layers), "fuzz.seg.nrrd");
        (void)m;
    } catch (const clearview::InputError&) {
    }
    return 0;
}
