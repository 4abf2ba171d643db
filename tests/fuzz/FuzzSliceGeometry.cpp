// libFuzzer target: series assembly from DICOM slice headers (positions, orientations, spacings),
// as io/SliceGeometry does it before any voxel is read. Bytes become up to 12 slices of doubles.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "fuzz/AssembleSlices.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    constexpr std::size_t kPerSlice = 11 * sizeof(double);
    std::vector<clearview::io::SlicePlacement> slices;
    for (std::size_t off = 0; off + kPerSlice <= size && slices.size() < 12; off += kPerSlice) {
        double v[11];
        std::memcpy(v, data + off, sizeof v);
        clearview::io::SlicePlacement p;
        p.position = {v[0], v[1], v[2]};
        p.rowDirection = clearview::normalize(clearview::Vec3{v[3], v[4], v[5]});
        p.colDirection = clearview::normalize(clearview::Vec3{v[6], v[7], v[8]});
        p.columnSpacing = v[9];
        p.rowSpacing = v[10];
        slices.push_back(p);
    }
    if (!slices.empty())
        clearview::fuzz::assembleTinySeries(slices, 4, 3, 100);
    return 0;
}
