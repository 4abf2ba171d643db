#include "io/MeshFormats.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <unordered_map>

#include "core/Error.h"

namespace clearview::io {

namespace {

std::string shown(const std::string& s) {
    std::string out;
    for (char c : s.substr(0, 40))
        out += (c >= 32 && c < 127) ? c : '?';
    return s.size() > 40 ? out + "..." : out;
}

// Lines of a text file, without their line ends, with their numbers (from 1).
class Lines {
  public:
    explicit Lines(const std::string& text) : t_(text) {}
    bool next(std::string& line) {
        if (pos_ >= t_.size())
            return false;
        std::size_t eol = t_.find('\n', pos_);
        if (eol == std::string::npos)
            eol = t_.size();
        line.assign(t_, pos_, eol - pos_);
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        pos_ = eol + 1;
        ++number_;
        return true;
    }
    std::size_t number() const { return number_; }
    std::size_t position() const { return pos_; }

  private:
    const std::string& t_;
    std::size_t pos_ = 0, number_ = 0;
};

// Whitespace-separated words of a line (at most `max`).
std::vector<std::string> words(const std::string& line, std::size_t max = 4096) {
    std::vector<std::string> out;
    std::size_t i = 0;
    while (i < line.size() && out.size() < max) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t'))
            ++i;
        if (i >= line.size())
            break;
        const std::size_t start = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t')
            ++i;
        out.push_back(line.substr(start, i - start));
    }
    return out;
}

bool toDouble(const std::string& s, double& v) {
    if (s.empty() || s.size() > 64)
        return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end != s.c_str() && *end == '\0';
}

void requireFinite(const Vec3& p, std::size_t n, const std::string& path) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw InputError(path + ": vertex " + std::to_string(n + 1) +
                         " is not a finite point (NaN or infinite coordinates)");
}

void limitVertices(std::size_t n, const std::string& path) {
    if (n > kMaxMeshVertices)
        throw InputError(path + ": the mesh has more than " + std::to_string(kMaxMeshVertices) +
                         " vertices, more than this program reads");
}
void limitIndices(std::size_t n, const std::string& path) {
    if (n > kMaxMeshIndices)
        throw InputError(path + ": the mesh has more than " + std::to_string(kMaxMeshIndices) +
                         " face corners, more than this program reads");
}

// ---- STL ----

// Exact positions merged (as vtkMergePoints does); -0 and +0 are one position.
class VertexMerger {
  public:
    explicit VertexMerger(PolygonMesh& m) : m_(m) {}
    std::uint32_t add(float x, float y, float z) {
        const Key k{bits(x), bits(y), bits(z)};
        const auto [it, inserted] = index_.emplace(k, std::uint32_t(m_.vertices.size()));
        if (inserted)
            m_.vertices.push_back({x, y, z});
        return it->second;
    }

  private:
    struct Key {
        std::uint32_t x, y, z;
        bool operator==(const Key&) const = default;
    };
    struct Hash {
        std::size_t operator()(const Key& k) const {
            return (std::size_t(k.x) * 0x9E3779B97F4A7C15ull) ^
                   (std::size_t(k.y) * 0xC2B2AE3D27D4EB4Full) ^ std::size_t(k.z);
        }
    };
    static std::uint32_t bits(float f) {
        if (f == 0)
            f = 0;  // -0
        return std::bit_cast<std::uint32_t>(f);
    }
    PolygonMesh& m_;
    std::unordered_map<Key, std::uint32_t, Hash> index_;
};

float littleFloat(const unsigned char* p) {
    std::uint32_t u = std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 |
                      std::uint32_t(p[3]) << 24;
    return std::bit_cast<float>(u);
}

PolygonMesh parseTextStlLines(const std::string& b, const std::string& path);

PolygonMesh parseBinaryStl(const std::string& b, const std::string& path, std::uint64_t count) {
    PolygonMesh m;
    limitVertices(std::size_t(count * 3), path);
    VertexMerger merge(m);
    const auto* p = reinterpret_cast<const unsigned char*>(b.data()) + 84;
    m.indices.reserve(std::size_t(count * 3));
    m.offsets.reserve(std::size_t(count + 1));
    for (std::uint64_t t = 0; t < count; ++t, p += 50) {
        for (int v = 0; v < 3; ++v) {
            const unsigned char* q = p + 12 + std::ptrdiff_t(12) * v;
            const float x = littleFloat(q), y = littleFloat(q + 4), z = littleFloat(q + 8);
            if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
                throw InputError(path + ": corner " + std::to_string(v + 1) + " of triangle " +
                                 std::to_string(t + 1) +
                                 " is not a finite point (NaN or infinite coordinates)");
            m.indices.push_back(merge.add(x, y, z));
        }
        m.offsets.push_back(m.indices.size());
    }
    return m;
}

PolygonMesh parseTextStl(const std::string& b, const std::string& path) {
    try {
        return parseTextStlLines(b, path);
    } catch (const InputError&) {
        // A file cut inside a line ends without a line end, its last line no "endsolid": say so
        // rather than quote the fragment.
        const std::size_t start = b.rfind('\n') == std::string::npos ? 0 : b.rfind('\n') + 1;
        const std::size_t word = b.find_first_not_of(" \t\r", start);
        if (!b.empty() && b.back() != '\n' && word != std::string::npos &&
            b.compare(word, 8, "endsolid") != 0)
            throw InputError(
                path + ": the text STL file ends in the middle of a line: the file is cut short");
        throw;
    }
}

PolygonMesh parseTextStlLines(const std::string& b, const std::string& path) {
    PolygonMesh m;
    VertexMerger merge(m);
    Lines lines(b);
    std::string line;
    bool inFacet = false, inLoop = false, ended = false;
    std::size_t corners = 0;
    while (lines.next(line)) {
        const std::vector<std::string> w = words(line, 8);
        if (w.empty())
            continue;
        const std::string at = path + ", line " + std::to_string(lines.number());
        const std::string& k = w[0];
        if (k == "solid") {
            continue;
        } else if (k == "facet") {
            if (inFacet)
                throw InputError(at + ": a facet begins inside another facet");
            inFacet = true;
            corners = 0;
        } else if (k == "outer") {
            if (!inFacet || inLoop)
                throw InputError(at + ": \"outer loop\" outside a facet");
            inLoop = true;
        } else if (k == "vertex") {
            if (!inLoop)
                throw InputError(at + ": a vertex outside a facet's loop");
            double v[3];
            if (w.size() < 4 || !toDouble(w[1], v[0]) || !toDouble(w[2], v[1]) ||
                !toDouble(w[3], v[2]))
                throw InputError(at + ": the vertex does not give three numbers");
            if (!std::isfinite(float(v[0])) || !std::isfinite(float(v[1])) ||
                !std::isfinite(float(v[2])))
                throw InputError(
                    at + ": the vertex is not a finite point (NaN or infinite coordinates)");
            limitVertices(m.vertices.size() + 1, path);
            limitIndices(m.indices.size() + 1, path);
            m.indices.push_back(merge.add(float(v[0]), float(v[1]), float(v[2])));
            ++corners;
        } else if (k == "endloop") {
            if (!inLoop)
                throw InputError(at + ": \"endloop\" without a loop");
            inLoop = false;
        } else if (k == "endfacet") {
            if (!inFacet || inLoop)
                throw InputError(at + ": \"endfacet\" without a whole facet");
            if (corners < 3)
                throw InputError(at + ": a facet with " + std::to_string(corners) +
                                 " corners (a triangle needs 3)");
            m.offsets.push_back(m.indices.size());
            inFacet = false;
        } else if (k == "endsolid") {
            if (inFacet)
                throw InputError(at + ": \"endsolid\" inside a facet");
            ended = true;
            break;
        } else {
            throw InputError(at + ": \"" + shown(k) + "\" is not a word of a text STL file");
        }
    }
    if (!ended)
        throw InputError(path + ": the text STL file ends " +
                         (inFacet ? "inside a facet" : "before its \"endsolid\" line") +
                         ": the file is cut short");
    return m;
}

// ---- PLY ----

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

bool plyType(const std::string& s, PlyType& t) {
    static const std::pair<const char*, PlyType> kNames[] = {
        {"char", PlyType::Int8},      {"int8", PlyType::Int8},       {"uchar", PlyType::UInt8},
        {"uint8", PlyType::UInt8},    {"short", PlyType::Int16},     {"int16", PlyType::Int16},
        {"ushort", PlyType::UInt16},  {"uint16", PlyType::UInt16},   {"int", PlyType::Int32},
        {"int32", PlyType::Int32},    {"uint", PlyType::UInt32},     {"uint32", PlyType::UInt32},
        {"float", PlyType::Float32},  {"float32", PlyType::Float32}, {"double", PlyType::Float64},
        {"float64", PlyType::Float64}};
    for (const auto& [n, v] : kNames)
        if (s == n) {
            t = v;
            return true;
        }
    return false;
}

std::size_t plySize(PlyType t) {
    switch (t) {
        case PlyType::Int8:
        case PlyType::UInt8:
            return 1;
        case PlyType::Int16:
        case PlyType::UInt16:
            return 2;
        case PlyType::Int32:
        case PlyType::UInt32:
        case PlyType::Float32:
            return 4;
        case PlyType::Float64:
            return 8;
    }
    return 1;
}

struct PlyProperty {
    std::string name;
    PlyType type = PlyType::Float32;
    bool list = false;
    PlyType countType = PlyType::UInt8;
};

struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> properties;
};

// Values of the body, in order: text words or binary numbers.
class PlyReader {
  public:
    PlyReader(const std::string& b, std::size_t start, int format, const std::string& path)
        : b_(b), pos_(start), format_(format), path_(path) {}
    std::size_t left() const { return b_.size() - std::min(pos_, b_.size()); }
    double value(PlyType t, const char* what) {
        if (format_ == 0) {
            while (pos_ < b_.size() && std::isspace(static_cast<unsigned char>(b_[pos_])))
                ++pos_;
            const std::size_t start = pos_;
            while (pos_ < b_.size() && !std::isspace(static_cast<unsigned char>(b_[pos_])))
                ++pos_;
            if (start == pos_)
                cutShort(what);
            double v = 0;
            if (!toDouble(b_.substr(start, pos_ - start), v))
                throw InputError(path_ + ": the PLY data hold \"" +
                                 shown(b_.substr(start, pos_ - start)) + "\" where a number (" +
                                 what + ") belongs");
            return v;
        }
        const std::size_t n = plySize(t);
        if (left() < n)
            cutShort(what);
        unsigned char raw[8];
        std::memcpy(raw, b_.data() + pos_, n);
        pos_ += n;
        if (format_ == 2)
            std::reverse(raw, raw + n);
        switch (t) {
            case PlyType::Int8:
                return double(int8_t(raw[0]));
            case PlyType::UInt8:
                return raw[0];
            case PlyType::Int16: {
                int16_t x;
                std::memcpy(&x, raw, 2);
                return x;
            }
            case PlyType::UInt16: {
                uint16_t x;
                std::memcpy(&x, raw, 2);
                return x;
            }
            case PlyType::Int32: {
                int32_t x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::UInt32: {
                uint32_t x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::Float32: {
                float x;
                std::memcpy(&x, raw, 4);
                return x;
            }
            case PlyType::Float64: {
                double x;
                std::memcpy(&x, raw, 8);
                return x;
            }
        }
        return 0;
    }
    [[noreturn]] void cutShort(const char* what) const {
        throw InputError(path_ + ": the PLY data end before " + what +
                         " (the header declares more than the file holds: "
                         "the file is cut short or its counts are wrong)");
    }

  private:
    const std::string& b_;
    std::size_t pos_;
    int format_;  // 0 text, 1 binary little-endian, 2 binary big-endian
    const std::string& path_;
};

}  // namespace

PolygonMesh parseStl(const std::string& b, const std::string& path) {
    const std::size_t first = b.find_first_not_of(" \t\r\n");
    // Binary STL headers often start with "solid" too (CAD exporters write the part's name there):
    // after the 80-byte header, text holds no NUL or other control bytes, binary data nearly always
    // does (the triangle count's high bytes, the attribute bytes).
    const bool textual = [&] {
        for (std::size_t k = 80; k < std::min<std::size_t>(b.size(), 80 + 4096); ++k) {
            const auto c = static_cast<unsigned char>(b[k]);
            if (c < 32 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v')
                return false;
        }
        return true;
    }();
    const bool startsSolid =
        first != std::string::npos && b.compare(first, 5, "solid") == 0 && textual;
    if (b.size() >= 84) {
        const auto* p = reinterpret_cast<const unsigned char*>(b.data());
        const std::uint64_t count = std::uint64_t(p[80]) | std::uint64_t(p[81]) << 8 |
                                    std::uint64_t(p[82]) << 16 | std::uint64_t(p[83]) << 24;
        const std::uint64_t need = 84 + 50 * count;
        if (need == b.size() || (!startsSolid && need < b.size()))
            return parseBinaryStl(b, path, count);
        if (!startsSolid)
            throw InputError(path + ": the binary STL file declares " + std::to_string(count) +
                             " triangles (" + std::to_string(need) + " bytes) but holds " +
                             std::to_string(b.size()) + " bytes: the file is cut short or damaged");
    } else if (!startsSolid) {
        throw InputError(path + ": not an STL file (" + std::to_string(b.size()) +
                         " bytes, shorter than a binary STL header)");
    }
    return parseTextStl(b, path);
}

PolygonMesh parseObj(const std::string& b, const std::string& path) {
    PolygonMesh m;
    Lines lines(b);
    std::string line;
    struct Pending {
        std::size_t line;
        long long index;
    };
    // Positive indices may point forward; they are checked against the final count.
    std::vector<Pending> forward;
    bool sawRecord = false;
    while (lines.next(line)) {
        if (line.empty() || line[0] == '#')
            continue;
        const std::vector<std::string> w = words(line);
        if (w.empty())
            continue;
        const std::string at = path + ", line " + std::to_string(lines.number());
        if (w[0] == "v") {
            sawRecord = true;
            double c[3];
            if (w.size() < 4 || !toDouble(w[1], c[0]) || !toDouble(w[2], c[1]) ||
                !toDouble(w[3], c[2]))
                throw InputError(at + ": the vertex does not give three numbers");
            const Vec3 p{c[0], c[1], c[2]};
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw InputError(at + ": vertex " + std::to_string(m.vertices.size() + 1) +
                                 " is not a finite point (NaN or infinite coordinates)");
            limitVertices(m.vertices.size() + 1, path);
            m.vertices.push_back(p);
        } else if (w[0] == "f") {
            sawRecord = true;
            if (w.size() < 4)
                throw InputError(at + ": a face with " + std::to_string(w.size() - 1) +
                                 " corners (a face needs at least 3)");
            for (std::size_t k = 1; k < w.size(); ++k) {
                const std::string number = w[k].substr(0, w[k].find('/'));
                char* end = nullptr;
                errno = 0;
                const long long v = std::strtoll(number.c_str(), &end, 10);
                if (number.empty() || end != number.c_str() + number.size() || errno == ERANGE)
                    throw InputError(at + ": \"" + shown(w[k]) + "\" is not a vertex number");
                long long index = 0;
                if (v == 0)
                    throw InputError(at + ": vertex number 0 (OBJ numbers vertices from 1)");
                if (v < 0) {  // counted back from the last vertex so far
                    index = (long long)m.vertices.size() + v;
                    if (index < 0)
                        throw InputError(at + ": vertex number " + std::to_string(v) +
                                         " points before the first vertex (" +
                                         std::to_string(m.vertices.size()) + " so far)");
                } else {
                    index = v - 1;
                    if (index >= (long long)kMaxMeshVertices)
                        throw InputError(at + ": vertex number " + std::to_string(v) +
                                         " is beyond any vertex of the file");
                    if (index >= (long long)m.vertices.size())
                        forward.push_back({lines.number(), v});
                }
                limitIndices(m.indices.size() + 1, path);
                m.indices.push_back(std::uint32_t(index));
            }
            m.offsets.push_back(m.indices.size());
        } else if (w[0] == "vt" || w[0] == "vn" || w[0] == "vp" || w[0] == "l" || w[0] == "p" ||
                   w[0] == "g" || w[0] == "o" || w[0] == "s" || w[0] == "usemtl" ||
                   w[0] == "mtllib" || w[0] == "cstype" || w[0] == "deg" || w[0] == "curv" ||
                   w[0] == "parm" || w[0] == "end" || w[0] == "mg") {
            sawRecord = true;
        } else if (!sawRecord && lines.number() == 1) {
            throw InputError(at + ": not an OBJ file (\"" + shown(w[0]) +
                             "\" is not an OBJ record)");
        }
    }
    for (const Pending& f : forward)
        if (f.index > (long long)m.vertices.size())
            throw InputError(path + ", line " + std::to_string(f.line) + ": vertex number " +
                             std::to_string(f.index) + " is beyond the file's " +
                             std::to_string(m.vertices.size()) + " vertices");
    return m;
}

PolygonMesh parsePly(const std::string& b, const std::string& path) {
    if (b.compare(0, 3, "ply") != 0 || (b.size() > 3 && b[3] != '\n' && b[3] != '\r'))
        throw InputError(path + ": not a PLY file (no \"ply\" first line)");
    Lines lines(b);
    std::string line;
    lines.next(line);
    int format = -1;
    std::vector<PlyElement> elements;
    bool ended = false;
    while (lines.next(line)) {
        const std::vector<std::string> w = words(line, 16);
        const std::string at = path + ", header line " + std::to_string(lines.number());
        if (lines.number() > 10000)
            throw InputError(path + ": the PLY header has no end_header line");
        if (w.empty() || w[0] == "comment" || w[0] == "obj_info")
            continue;
        if (w[0] == "end_header") {
            ended = true;
            break;
        }
        if (w[0] == "format") {
            if (w.size() < 3 || w[2] != "1.0")
                throw InputError(at + ": PLY format \"" + shown(line) + "\" is not PLY 1.0");
            if (w[1] == "ascii")
                format = 0;
            else if (w[1] == "binary_little_endian")
                format = 1;
            else if (w[1] == "binary_big_endian")
                format = 2;
            else
                throw InputError(at + ": PLY format \"" + shown(w[1]) + "\" is not known");
        } else if (w[0] == "element") {
            double count = 0;
            if (w.size() != 3 || !toDouble(w[2], count) || !(count >= 0) ||
                count != std::floor(count) || count > 1e12)
                throw InputError(at + ": the element line \"" + shown(line) +
                                 "\" does not give a count");
            if (elements.size() >= 100)
                throw InputError(path + ": the PLY header declares more than 100 elements");
            elements.push_back({w[1], std::uint64_t(count), {}});
        } else if (w[0] == "property") {
            if (elements.empty())
                throw InputError(at + ": a property before any element");
            if (elements.back().properties.size() >= 1000)
                throw InputError(at + ": more than 1000 properties in one element");
            PlyProperty p;
            if (w.size() == 5 && w[1] == "list") {
                p.list = true;
                if (!plyType(w[2], p.countType) || !plyType(w[3], p.type))
                    throw InputError(at + ": the list property \"" + shown(line) +
                                     "\" has an unknown type");
                if (p.countType == PlyType::Float32 || p.countType == PlyType::Float64)
                    throw InputError(at + ": a list counted by a floating-point number");
                p.name = w[4];
            } else if (w.size() == 3) {
                if (!plyType(w[1], p.type))
                    throw InputError(at + ": the property \"" + shown(line) +
                                     "\" has an unknown type");
                p.name = w[2];
            } else {
                throw InputError(at + ": the property line \"" + shown(line) + "\" is malformed");
            }
            elements.back().properties.push_back(p);
        } else {
            throw InputError(at + ": \"" + shown(w[0]) + "\" is not a word of a PLY header");
        }
    }
    if (!ended)
        throw InputError(path + ": the PLY header has no end_header line (the file is cut short)");
    if (format < 0)
        throw InputError(path + ": the PLY header has no format line");

    PolygonMesh m;
    PlyReader in(b, lines.position(), format, path);
    bool haveVertices = false;
    for (const PlyElement& e : elements) {
        // Every item takes at least a byte (binary) or two characters (text): a count beyond what
        // the file can hold is refused before anything is reserved.
        std::size_t least = 0;
        for (const PlyProperty& p : e.properties)
            least += format == 0 ? 2 : plySize(p.list ? p.countType : p.type);
        if (least > 0 && e.count > in.left() / least)
            throw InputError(
                path + ": the PLY header declares " + std::to_string(e.count) + " " +
                shown(e.name) + " items, more than the file's " + std::to_string(in.left()) +
                " bytes of data can hold: the file is cut short or its counts are wrong");
        if (e.name == "vertex") {
            if (haveVertices)
                throw InputError(path + ": the PLY file has two vertex elements");
            haveVertices = true;
            int xyz[3] = {-1, -1, -1};
            for (std::size_t k = 0; k < e.properties.size(); ++k)
                for (int a = 0; a < 3; ++a)
                    if (e.properties[k].name == std::string(1, char('x' + a)) &&
                        !e.properties[k].list)
                        xyz[a] = int(k);
            if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
                throw InputError(path + ": the PLY vertices have no x, y and z");
            limitVertices(std::size_t(e.count), path);
            m.vertices.reserve(std::size_t(e.count));
            for (std::uint64_t n = 0; n < e.count; ++n) {
                Vec3 v;
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    const PlyProperty& p = e.properties[k];
                    if (p.list) {
                        const double c = in.value(p.countType, "a vertex");
                        if (!(c >= 0) || c > 1e6)
                            throw InputError(path + ": a PLY vertex list count is not valid");
                        for (double i = 0; i < c; ++i)
                            in.value(p.type, "a vertex");
                        continue;
                    }
                    const double x = in.value(p.type, "the last vertex");
                    for (int a = 0; a < 3; ++a)
                        if (int(k) == xyz[a])
                            v[a] = x;
                }
                requireFinite(v, std::size_t(n), path);
                m.vertices.push_back(v);
            }
        } else if (e.name == "face") {
            int list = -1;
            for (std::size_t k = 0; k < e.properties.size(); ++k)
                if (e.properties[k].list && (e.properties[k].name == "vertex_indices" ||
                                             e.properties[k].name == "vertex_index"))
                    list = int(k);
            if (list < 0)
                throw InputError(path + ": the PLY faces have no vertex_indices list");
            for (std::uint64_t f = 0; f < e.count; ++f) {
                for (std::size_t k = 0; k < e.properties.size(); ++k) {
                    const PlyProperty& p = e.properties[k];
                    if (!p.list) {
                        in.value(p.type, "the last face");
                        continue;
                    }
                    const double c = in.value(p.countType, "the last face");
                    if (!(c >= 0) || c != std::floor(c) || c > 1e6)
                        throw InputError(path + ": face " + std::to_string(f + 1) +
                                         " has a corner count that is not valid");
                    if (int(k) != list) {
                        for (double i = 0; i < c; ++i)
                            in.value(p.type, "the last face");
                        continue;
                    }
                    if (c < 3)
                        throw InputError(path + ": face " + std::to_string(f + 1) + " has " +
                                         std::to_string(int(c)) +
                                         " corners (a face needs at least 3)");
                    limitIndices(m.indices.size() + std::size_t(c), path);
                    for (double i = 0; i < c; ++i) {
                        const double index = in.value(p.type, "the last face");
                        if (!(index >= 0) || index != std::floor(index) ||
                            index >= double(kMaxMeshVertices))
                            throw InputError(
                                path + ": face " + std::to_string(f + 1) + " names vertex " +
                                std::to_string((long long)std::clamp(index, -1e18, 1e18)) +
                                ", which does not exist");
                        m.indices.push_back(std::uint32_t(index));
                    }
                    m.offsets.push_back(m.indices.size());
                }
            }
        } else {
            for (std::uint64_t n = 0; n < e.count; ++n)
                for (const PlyProperty& p : e.properties) {
                    if (!p.list) {
                        in.value(p.type, "the last element");
                        continue;
                    }
                    const double c = in.value(p.countType, "the last element");
                    if (!(c >= 0) || c > 1e6)
                        throw InputError(path + ": a PLY list count is not valid");
                    for (double i = 0; i < c; ++i)
                        in.value(p.type, "the last element");
                }
        }
    }
    for (std::size_t n = 0; n < m.indices.size(); ++n)
        if (m.indices[n] >= m.vertices.size()) {
            const std::size_t face = std::size_t(
                std::upper_bound(m.offsets.begin(), m.offsets.end(), n) - m.offsets.begin());
            throw InputError(path + ": face " + std::to_string(face) + " names vertex " +
                             std::to_string(m.indices[n]) + ", beyond the file's " +
                             std::to_string(m.vertices.size()) + " vertices (numbered from 0)");
        }
    return m;
}

}  // namespace clearview::io
