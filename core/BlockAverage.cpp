#include "core/BlockAverage.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace clearview::io {

Grid blockAveragedGrid(const Grid& grid, const std::array<int, 3>& factors) {
    Grid out = grid;
    for (int a = 0; a < 3; ++a) {
        out.dims[a] = blockCount(grid.dims[a], factors[a]);
        out.spacing[a] = grid.spacing[a] * factors[a];
    }
    // Voxel (0,0,0) of the result is the centre of the first block.
    out.origin =
        grid.indexToLps({(factors[0] - 1) / 2.0, (factors[1] - 1) / 2.0, (factors[2] - 1) / 2.0});
    return out;
}

void averageSlab(const int16_t* slab, int planes, int columns, int rows,
                 const std::array<int, 3>& factors, int16_t* out) {
    const int outColumns = blockCount(columns, factors[0]), outRows = blockCount(rows, factors[1]);
    const std::size_t plane = std::size_t(columns) * std::size_t(rows);
    std::vector<double> sum(static_cast<std::size_t>(outColumns));
    std::vector<int> count(static_cast<std::size_t>(outColumns));
    for (int j = 0; j < outRows; ++j) {
        std::fill(sum.begin(), sum.end(), 0.0);
        std::fill(count.begin(), count.end(), 0);
        for (int kk = 0; kk < planes; ++kk)
            for (int jj = j * factors[1]; jj < std::min(rows, (j + 1) * factors[1]); ++jj) {
                const int16_t* row =
                    slab + std::size_t(kk) * plane + std::size_t(jj) * std::size_t(columns);
                for (int ii = 0; ii < columns; ++ii) {
                    sum[std::size_t(ii / factors[0])] += row[ii];
                    ++count[std::size_t(ii / factors[0])];
                }
            }
        int16_t* dst = out + std::size_t(j) * std::size_t(outColumns);
        for (int i = 0; i < outColumns; ++i)
            dst[i] = int16_t(std::lround(sum[std::size_t(i)] / count[std::size_t(i)]));
    }
}

}  // namespace clearview::io
