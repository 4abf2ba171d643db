#include "BenchVolume.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <stdexcept>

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

void writeNrrd(const Volume& v, const std::string& path) {
    static_assert(std::endian::native == std::endian::little, "the header says little-endian");
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    const Grid& g = v.grid;
    f << "NRRD0004\ntype: short\ndimension: 3\nsizes: " << g.dims[0] << " " << g.dims[1] << " "
      << g.dims[2] << "\nspace: left-posterior-superior\nspace directions:";
    f.precision(17);
    for (int a = 0; a < 3; ++a) {
        const Vec3 d = g.direction.column(a) * g.spacing[a];
        f << " (" << d.x << "," << d.y << "," << d.z << ")";
    }
    f << "\nspace origin: (" << g.origin.x << "," << g.origin.y << "," << g.origin.z
      << ")\nendian: little\nencoding: raw\n\n";
    f.write(reinterpret_cast<const char*>(v.voxels.data()),
            std::streamsize(v.voxels.size() * sizeof(int16_t)));
    if (!f.flush())
        throw std::runtime_error("cannot write " + path);
}

}  // namespace clearview::bench
