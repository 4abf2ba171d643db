#include "core/MeshTopology.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace clearview::io {

bool isClosed(const Mesh& mesh) {
    if (mesh.triangles.empty())
        return false;
    std::unordered_map<std::uint64_t, int> uses;
    uses.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
        for (int e = 0; e < 3; ++e) {
            const std::uint64_t a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
            if (a == b)
                return false;  // a degenerate triangle has an edge of no length
            ++uses[std::min(a, b) << 32 | std::max(a, b)];
        }
    return std::all_of(uses.begin(), uses.end(), [](const auto& u) { return u.second == 2; });
}

int outwardNormalSign(const Mesh& mesh) {
    if (!isClosed(mesh))
        return 0;
    // Six times the signed volume (positive: the triangles wind counter-clockwise seen from
    // outside), and the agreement of the vertex normals with the winding's face normals.
    double volume = 0, agreement = 0;
    const Vec3 o = mesh.vertices.front();  // near the mesh, for precision
    for (const auto& t : mesh.triangles) {
        const Vec3 a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o,
                   c = mesh.vertices[t[2]] - o;
        const Vec3 face = cross(b - a, c - a);
        volume += dot(a, cross(b, c));
        if (mesh.normals.size() == mesh.vertices.size())
            agreement += dot(face, mesh.normals[t[0]] + mesh.normals[t[1]] + mesh.normals[t[2]]);
    }
    if (volume == 0 || agreement == 0)
        return 0;
    return (volume > 0) == (agreement > 0) ? 1 : -1;
}

}  // namespace clearview::io
