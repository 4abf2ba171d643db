#include "render/DataKey.h"

#include <charconv>

#include "io/data/Error.h"

namespace cv::render {

namespace {

bool startsWith(const std::string& s, const std::string& prefix) {
    return s.size() > prefix.size() && s.compare(0, prefix.size(), prefix) == 0;
}

}  // namespace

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

DataKey DataKey::parse(const std::string& text) {
    if (text.empty())
        return ct();
    if (startsWith(text, "meshfield:"))
        return meshField(text.substr(std::string("meshfield:").size()));
    if (startsWith(text, "mesh:"))
        return mesh(text.substr(std::string("mesh:").size()));
    if (startsWith(text, "segment:")) {
        DataKey key = segment({});
        const char* p = text.data() + std::string("segment:").size();
        const char* end = text.data() + text.size();
        while (true) {
            int v = 0;
            const auto [next, ec] = std::from_chars(p, end, v);
            if (ec != std::errc())
                break;
            key.segments.push_back(v);
            if (next == end)
                return key;
            if (*next != '+')
                break;
            p = next + 1;
        }
    }
    throw UsageError("\"" + text +
                     "\" names no layer data (a segment's label values, a mesh file)");
}

}  // namespace cv::render
