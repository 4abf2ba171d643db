// Triangle meshes from STL, OBJ or PLY files, taken to be in LPS mm: read as a regular file of at
// most 512 MB (core/BoundedFile.h), parsed and checked by our own parsers (io/MeshFormats.h),
// triangulated and given normals by VTK (non-Qt modules only). Throws clearview::InputError naming
// the file (also "not enough memory to read FILE" where memory runs out).
#pragma once

#include <string>

#include "core/Mesh.h"

namespace clearview::io {

Mesh readMesh(const std::string& path);

}  // namespace clearview::io
