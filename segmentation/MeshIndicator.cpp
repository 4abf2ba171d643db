#include "segmentation/MeshIndicator.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/Error.h"
#include "core/LabelMap.h"
#include "core/MeshTopology.h"
#include "segmentation/SmoothedIndicator.h"

namespace clearview::seg {

namespace {

// The point of triangle abc closest to p (Ericson, Real-Time Collision Detection, 5.1.5: the
// Voronoi region of p among the triangle's vertices, edges and face).
Vec3 closestOnTriangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return a;
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return a + ab * (d1 / (d1 - d3));
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = va + vb + vc;
    if (std::abs(denom) < 1e-300)
        return a;  // a degenerate triangle: its first vertex stands for it
    return a + ab * (vb / denom) + ac * (vc / denom);
}

// An open mesh has no inside: a tent of one voxel about the surface, 1 on it falling to 0 one
// voxel away (the unsigned distance to the nearest triangle), whose 0.5 level wraps the surface
// half a voxel off it on both sides. Already smooth: no Gaussian on top.
Volume shellField(const Mesh& mesh, const Grid& grid) {
    const double h = grid.spacing.x;
    const auto& d = grid.dims;
    std::vector<double> nearest(grid.voxelCount(), h);
    for (const auto& tri : mesh.triangles) {
        const Vec3 &a = mesh.vertices[tri[0]], &b = mesh.vertices[tri[1]],
                   &c = mesh.vertices[tri[2]];
        int lo[3], hi[3];
        for (int ax = 0; ax < 3; ++ax) {
            const double mn = std::min({a[ax], b[ax], c[ax]}) - h,
                         mx = std::max({a[ax], b[ax], c[ax]}) + h;
            lo[ax] = std::max(0, int(std::floor((mn - grid.origin[ax]) / h)));
            hi[ax] = std::min(d[ax] - 1, int(std::ceil((mx - grid.origin[ax]) / h)));
        }
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const Vec3 p = grid.origin + Vec3{i * h, j * h, k * h};
                    double& n = nearest[grid.linearIndex(i, j, k)];
                    n = std::min(n, length(p - closestOnTriangle(p, a, b, c)));
                }
    }
    Volume field;
    field.grid = grid;
    field.voxels.resize(nearest.size());
    for (std::size_t v = 0; v < nearest.size(); ++v)
        field.voxels[v] = int16_t(std::lround(kIndicatorOne * (1 - nearest[v] / h)));
    return field;
}

// A closed mesh's inside: an odd number of crossings along +x.
void fillInside(const Mesh& mesh, LabelMap& map) {
    const double h = map.grid.spacing.x;
    const auto& d = map.grid.dims;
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
}

}  // namespace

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
    map.sourcePath = mesh.sourcePath;  // messages name the mesh's file
    map.grid.spacing = {h, h, h};
    map.grid.direction = Mat3::diagonal({1, 1, 1});
    map.grid.origin = lo - Vec3{kMargin * h, kMargin * h, kMargin * h};
    for (int a = 0; a < 3; ++a)
        map.grid.dims[a] = int(std::ceil((hi[a] - lo[a]) / h)) + 2 * kMargin + 1;
    if (!isClosed(mesh))
        return shellField(mesh, map.grid);
    map.labels.assign(map.grid.voxelCount(), 0);
    fillInside(mesh, map);
    map.segments = {{1, "mesh", {255, 255, 255}}};
    return smoothedIndicator(map, {1});
}

}  // namespace clearview::seg
