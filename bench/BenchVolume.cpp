#include "BenchVolume.h"

#include <algorithm>
#include <cmath>

#include "io/VolumeReaders.h"

namespace clearview::bench {

Volume makeCube512(const std::string& sharedData) {
    return makeTallVolume(sharedData, 512);
}

Volume makeTallVolume(const std::string& sharedData, int nz) {
    const Volume src = io::readDicomSeries(sharedData + "/ct/philips-phantom-5mm", "");
    Volume v;
    v.grid = src.grid;
    v.grid.dims[2] = nz;
    v.grid.spacing.z = src.grid.spacing.z * (src.grid.dims[2] - 1) / (nz - 1);
    v.voxels.resize(v.grid.voxelCount());
    const std::size_t slice = std::size_t(src.grid.dims[0]) * src.grid.dims[1];
    for (int k = 0; k < nz; ++k) {
        const double z = double(k) * (src.grid.dims[2] - 1) / (nz - 1);
        const int k0 = std::min(int(z), src.grid.dims[2] - 2);
        const double w = z - k0;
        const int16_t* a = &src.voxels[std::size_t(k0) * slice];
        const int16_t* b = a + slice;
        int16_t* out = &v.voxels[std::size_t(k) * slice];
        for (std::size_t i = 0; i < slice; ++i)
            out[i] = int16_t(std::lround((1 - w) * a[i] + w * b[i]));
    }
    return v;
}

Volume loadGeHead(const std::string& sharedData) {
    return io::readDicomSeries(sharedData + "/ct/ge-head-tilt-gaps", "");
}

}  // namespace clearview::bench
