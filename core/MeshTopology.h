// What a mesh encloses: whether it is closed (every edge shared by exactly two triangles) and
// which way its vertex normals point. A closed mesh that a crop box or a clip plane opens shows
// its inside through the cut; the renderer draws a cap there (the cut face), the way the CT's own
// surfaces show theirs, and needs the normals' outward sense to know where the inside is.
#pragma once

#include "core/Mesh.h"

namespace clearview::io {

// Whether every edge of the mesh is shared by exactly two of its triangles (no border, no fin).
bool isClosed(const Mesh& mesh);

// +1 where the vertex normals point out of the volume the mesh encloses, -1 where they point in,
// 0 for a mesh that is not closed (or encloses no volume): the sign to multiply normals by so
// that they point out. Decided from the triangles' winding (the sign of the enclosed volume) and
// how the vertex normals agree with it.
int outwardNormalSign(const Mesh& mesh);

}  // namespace clearview::io
