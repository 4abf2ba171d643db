#include "segmentation/MeshIndicator.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/data/Error.h"
#include "io/data/LabelMap.h"
#include "segmentation/SmoothedIndicator.h"

namespace cv::seg {

Volume meshIndicator(const Mesh& mesh, double spacingMm) {
    if (mesh.triangles.empty() || mesh.vertices.empty())
        throw InputError("the mesh has no triangles to measure to");
    Vec3 lo = mesh.vertices.front(), hi = lo;
    for (const Vec3& v : mesh.vertices)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], v[a]);
            hi[a] = std::max(hi[a], v[a]);
        }
    constexpr int kMargin = 6, kMaxSide = 256;  // room for the smoothing's tails
    double h = std::max(spacingMm, 0.1);
    for (int a = 0; a < 3; ++a)
        h = std::max(h, (hi[a] - lo[a]) / (kMaxSide - 2 * kMargin));
    LabelMap map;
    map.grid.spacing = {h, h, h};
    map.grid.direction = Mat3::diagonal({1, 1, 1});
    map.grid.origin = lo - Vec3{kMargin * h, kMargin * h, kMargin * h};
    for (int a = 0; a < 3; ++a)
        map.grid.dims[a] = int(std::ceil((hi[a] - lo[a]) / h)) + 2 * kMargin + 1;
    const auto& d = map.grid.dims;
    map.labels.assign(map.grid.voxelCount(), 0);
    // Each row along x at (y_j, z_k): the x of every triangle it crosses; inside between pairs.
    std::vector<std::vector<std::size_t>> byRow(std::size_t(d[1]) * std::size_t(d[2]));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const auto& tri = mesh.triangles[t];
        double y0 = 1e300, y1 = -1e300, z0 = 1e300, z1 = -1e300;
        for (const uint32_t vi : tri) {
            y0 = std::min(y0, mesh.vertices[vi].y), y1 = std::max(y1, mesh.vertices[vi].y);
            z0 = std::min(z0, mesh.vertices[vi].z), z1 = std::max(z1, mesh.vertices[vi].z);
        }
        const int j0 = std::max(0, int(std::ceil((y0 - map.grid.origin.y) / h))),
                  j1 = std::min(d[1] - 1, int(std::floor((y1 - map.grid.origin.y) / h)));
        const int k0 = std::max(0, int(std::ceil((z0 - map.grid.origin.z) / h))),
                  k1 = std::min(d[2] - 1, int(std::floor((z1 - map.grid.origin.z) / h)));
        for (int k = k0; k <= k1; ++k)
            for (int j = j0; j <= j1; ++j)
                byRow[std::size_t(k) * std::size_t(d[1]) + std::size_t(j)].push_back(t);
    }
    std::vector<double> xs;
    for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j) {
            // Rows nudged off the voxel centres by an irrational fraction, so that they pass
            // between vertices and edges rather than through them.
            const double y = map.grid.origin.y + (j + 1e-4 * 0.61803398875) * h;
            const double z = map.grid.origin.z + (k + 1e-4 * 0.41421356237) * h;
            xs.clear();
            for (const std::size_t t : byRow[std::size_t(k) * std::size_t(d[1]) + std::size_t(j)]) {
                const Vec3 &a = mesh.vertices[mesh.triangles[t][0]],
                           &b = mesh.vertices[mesh.triangles[t][1]],
                           &c = mesh.vertices[mesh.triangles[t][2]];
                // Barycentric coordinates of (y, z) in the triangle's projection onto the yz plane.
                const double det = (b.y - a.y) * (c.z - a.z) - (c.y - a.y) * (b.z - a.z);
                if (std::abs(det) < 1e-18)
                    continue;
                const double u = ((y - a.y) * (c.z - a.z) - (c.y - a.y) * (z - a.z)) / det;
                const double v = ((b.y - a.y) * (z - a.z) - (y - a.y) * (b.z - a.z)) / det;
                if (u < 0 || v < 0 || u + v > 1)
                    continue;
                xs.push_back(a.x + u * (b.x - a.x) + v * (c.x - a.x));
            }
            std::sort(xs.begin(), xs.end());
            for (std::size_t n = 0; n + 1 < xs.size(); n += 2) {
                const int i0 = std::max(0, int(std::ceil((xs[n] - map.grid.origin.x) / h)));
                const int i1 =
                    std::min(d[0] - 1, int(std::floor((xs[n + 1] - map.grid.origin.x) / h)));
                for (int i = i0; i <= i1; ++i)
                    map.labels[map.grid.linearIndex(i, j, k)] = 1;
            }
        }
    map.segments = {{1, "mesh", {255, 255, 255}}};
    return smoothedIndicator(map, {1});
}

}  // namespace cv::seg
