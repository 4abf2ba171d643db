#include "render/DataKey.h"

namespace clearview::render {

std::string DataKey::text() const {
    switch (kind) {
        case Kind::Ct:
            return "";
        case Kind::Segment: {
            std::string out = "segment:";
            for (std::size_t i = 0; i < segments.size(); ++i)
                out += (i ? "+" : "") + std::to_string(segments[i]);
            return out;
        }
        case Kind::Mesh:
            return "mesh:" + path;
        case Kind::MeshField:
            return "meshfield:" + path;
    }
    return "";
}

}  // namespace clearview::render
