// A triangle mesh in our own terms: vertices and per-vertex normals in LPS mm, triangles as index
// triples. Read from STL, OBJ or PLY by io/; drawn as a layer by render/.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/Math.h"

namespace clearview {

struct Mesh {
    std::vector<Vec3> vertices;  // LPS mm
    std::vector<Vec3> normals;   // unit, one per vertex
    std::vector<std::array<uint32_t, 3>> triangles;
    std::string sourcePath;
};

}  // namespace clearview
