// libFuzzer target: our STL, OBJ and PLY parsers (io/MeshFormats.h), which check every mesh
// before VTK sees it. Any input must give a mesh whose every index names one of its finite
// vertices, or throw clearview::InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "core/Error.h"
#include "io/MeshFormats.h"

namespace {

void check(const clearview::io::PolygonMesh& m) {
    if (m.offsets.empty() || m.offsets.front() != 0 || m.offsets.back() != m.indices.size())
        std::abort();
    for (std::size_t p = 0; p + 1 < m.offsets.size(); ++p)
        if (m.offsets[p + 1] < m.offsets[p] + 3)
            std::abort();  // every face has three corners or more
    for (std::uint32_t i : m.indices)
        if (i >= m.vertices.size())
            std::abort();
    for (const clearview::Vec3& v : m.vertices)
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
            std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    for (auto parse :
         {&clearview::io::parseStl, &clearview::io::parseObj, &clearview::io::parsePly}) {
        try {
            check(parse(bytes, "fuzz.mesh"));
        } catch (const clearview::InputError&) {
        }
    }
    return 0;
}
