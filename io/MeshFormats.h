// Our own parsers of STL (binary and text), OBJ and PLY (text, binary little- and big-endian)
// meshes: every face index is checked against the vertex count, every count against the bytes
// that are there, and every vertex must be a finite point, before any other library sees the mesh
// (VTK's readers crashed on faces pointing past the vertices and on a PLY header without a body).
// Pure functions of the file's bytes (no file access, no VTK): the fuzzing target exercises them.
// Every problem is an InputError naming `path`.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/Math.h"

namespace clearview::io {

// Polygons over vertices, as stored: polygon p has the indices
// indices[offsets[p] .. offsets[p + 1]), each a valid vertex index.
struct PolygonMesh {
    std::vector<Vec3> vertices;  // LPS mm, finite
    std::vector<std::uint32_t> indices;
    std::vector<std::size_t> offsets{0};
    std::size_t polygons() const { return offsets.size() - 1; }
};

// The most vertices and indices a mesh may hold (far beyond any anatomical surface).
inline constexpr std::size_t kMaxMeshVertices = std::size_t(1) << 27;
inline constexpr std::size_t kMaxMeshIndices = std::size_t(1) << 29;

// STL: binary (80-byte header, triangle count, 50 bytes a triangle; the count must match the
// file's size) or text ("solid ... facet ... vertex x y z ... endsolid"). Vertices at identical
// positions are merged, as VTK's reader does, so the surface is connected.
PolygonMesh parseStl(const std::string& bytes, const std::string& path);

// OBJ: "v x y z [w]" and "f a b c ..." with indices from 1 (negative: counted back from the
// last vertex), "a/t/n" forms accepted; lines, points, texture and normal records ignored.
PolygonMesh parseObj(const std::string& bytes, const std::string& path);

// PLY 1.0: the vertex element with float properties x, y, z, and the face element with a list
// property vertex_indices (or vertex_index); other elements and properties are skipped.
PolygonMesh parsePly(const std::string& bytes, const std::string& path);

}  // namespace clearview::io
