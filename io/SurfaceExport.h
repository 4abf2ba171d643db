// A segment's surface as an STL file in LPS mm: VTK's flying edges at 0.5 on its smoothed
// indicator (segmentation/SmoothedIndicator.h), the same surface the renderer draws. Atomic.
#pragma once

#include <string>

#include "core/Volume.h"

namespace clearview::io {

// `indicator`: int16 0..32767 for 0..1 on its grid in LPS. Returns the number of triangles.
// Throws OutputError when writing fails (or the file exists and !overwrite), InputError when the
// indicator holds no surface.
std::size_t writeSurfaceStl(const std::string& path, const Volume& indicator, bool overwrite);

}  // namespace clearview::io
