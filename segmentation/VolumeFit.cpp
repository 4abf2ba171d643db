#include "segmentation/VolumeFit.h"

#include <cmath>
#include <cstdio>

namespace cv::seg {

namespace {

int reducedSize(int size, int factor) { return (size + factor - 1) / factor; }

std::size_t textureBytes(const std::array<int, 3>& dims) {
    return std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]) * sizeof(int16_t);
}

}  // namespace

VolumeFit planVolumeFit(const Grid& grid, const VolumeLimits& limits) {
    VolumeFit fit;
    auto update = [&] {
        for (int a = 0; a < 3; ++a) fit.dims[a] = reducedSize(grid.dims[a], fit.factors[a]);
    };
    if (limits.maxTextureSize > 0)
        for (int a = 0; a < 3; ++a)
            fit.factors[a] = std::max(1, reducedSize(grid.dims[a], limits.maxTextureSize));
    update();
    while (limits.budgetBytes > 0 && textureBytes(fit.dims) > limits.budgetBytes) {
        int finest = -1;
        for (int a = 0; a < 3; ++a) {
            if (fit.dims[a] <= 1) continue;
            if (finest < 0) {
                finest = a;
                continue;
            }
            const double sa = grid.spacing[a] * fit.factors[a], sf = grid.spacing[finest] * fit.factors[finest];
            if (sa < sf - 1e-9 || (std::abs(sa - sf) <= 1e-9 && fit.dims[a] > fit.dims[finest])) finest = a;
        }
        if (finest < 0) break;  // a single voxel: nothing left to reduce
        ++fit.factors[finest];
        update();
    }
    return fit;
}

Volume downsample(const Volume& volume, std::array<int, 3> factors) {
    const Grid& g = volume.grid;
    Volume out;
    out.study = volume.study;
    out.warnings = volume.warnings;
    out.grid = g;
    for (int a = 0; a < 3; ++a) {
        out.grid.dims[a] = reducedSize(g.dims[a], factors[a]);
        out.grid.spacing[a] = g.spacing[a] * factors[a];
    }
    // Voxel (0,0,0) of the result is the centre of the first block.
    out.grid.origin = g.indexToLps({(factors[0] - 1) / 2.0, (factors[1] - 1) / 2.0, (factors[2] - 1) / 2.0});
    out.voxels.assign(out.grid.voxelCount(), 0);
    const auto& d = out.grid.dims;
    std::vector<double> sum(static_cast<std::size_t>(d[0]));
    std::vector<int> count(static_cast<std::size_t>(d[0]));
    for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j) {
            std::fill(sum.begin(), sum.end(), 0.0);
            std::fill(count.begin(), count.end(), 0);
            for (int kk = k * factors[2]; kk < std::min(g.dims[2], (k + 1) * factors[2]); ++kk)
                for (int jj = j * factors[1]; jj < std::min(g.dims[1], (j + 1) * factors[1]); ++jj) {
                    const int16_t* row = &volume.voxels[g.linearIndex(0, jj, kk)];
                    for (int ii = 0; ii < g.dims[0]; ++ii) {
                        sum[std::size_t(ii / factors[0])] += row[ii];
                        ++count[std::size_t(ii / factors[0])];
                    }
                }
            int16_t* dst = &out.voxels[out.grid.linearIndex(0, j, k)];
            for (int i = 0; i < d[0]; ++i) dst[i] = int16_t(std::lround(sum[std::size_t(i)] / count[std::size_t(i)]));
        }
    return out;
}

std::string fitNotice(const Grid& before, const VolumeFit& fit, const VolumeLimits& limits) {
    char text[512];
    const bool overTexture = limits.maxTextureSize > 0 && (before.dims[0] > limits.maxTextureSize ||
                                                           before.dims[1] > limits.maxTextureSize ||
                                                           before.dims[2] > limits.maxTextureSize);
    std::string why;
    if (overTexture) why = "the GPU's 3D texture limit of " + std::to_string(limits.maxTextureSize) + " voxels a side";
    if (limits.budgetBytes > 0 && textureBytes(before.dims) > limits.budgetBytes) {
        if (!why.empty()) why += " and ";
        why += "the volume memory budget of " + std::to_string(limits.budgetBytes >> 20) + " MB";
    }
    std::snprintf(text, sizeof text,
                  "the volume (%dx%dx%d voxels of %.2f x %.2f x %.2f mm) is shown averaged over %dx%dx%d voxel "
                  "blocks (%dx%dx%d voxels of %.2f x %.2f x %.2f mm) to fit %s; segment surfaces "
                  "exported as STL keep the full resolution",
                  before.dims[0], before.dims[1], before.dims[2], before.spacing[0], before.spacing[1],
                  before.spacing[2], fit.factors[0], fit.factors[1], fit.factors[2], fit.dims[0], fit.dims[1],
                  fit.dims[2], before.spacing[0] * fit.factors[0], before.spacing[1] * fit.factors[1],
                  before.spacing[2] * fit.factors[2], why.c_str());
    return text;
}

}  // namespace cv::seg
