#include "io/NrrdReader.h"

#include <zlib.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/VolumeReaders.h"
#include "io/data/Error.h"

namespace cv::io {

namespace fs = std::filesystem;

int NrrdHeader::bytesPerVoxel() const {
    if (type == "int8" || type == "uint8") return 1;
    if (type == "int16" || type == "uint16") return 2;
    if (type == "int32" || type == "uint32" || type == "float") return 4;
    if (type == "double") return 8;
    return 0;
}

namespace {

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r");
    const auto b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

std::string canonicalType(const std::string& t) {
    static const std::pair<const char*, const char*> names[] = {
        {"signed char", "int8"}, {"int8", "int8"}, {"int8_t", "int8"}, {"char", "int8"},
        {"uchar", "uint8"}, {"unsigned char", "uint8"}, {"uint8", "uint8"}, {"uint8_t", "uint8"},
        {"short", "int16"}, {"short int", "int16"}, {"signed short", "int16"}, {"int16", "int16"},
        {"int16_t", "int16"}, {"ushort", "uint16"}, {"unsigned short", "uint16"},
        {"uint16", "uint16"}, {"uint16_t", "uint16"}, {"int", "int32"}, {"signed int", "int32"},
        {"int32", "int32"}, {"int32_t", "int32"}, {"uint", "uint32"}, {"unsigned int", "uint32"},
        {"uint32", "uint32"}, {"uint32_t", "uint32"}, {"float", "float"}, {"double", "double"}};
    for (const auto& [from, to] : names)
        if (t == from) return to;
    return {};
}

std::vector<double> numbersIn(const std::string& s) {
    std::vector<double> out;
    std::string cleaned = s;
    for (char& c : cleaned)
        if (c == '(' || c == ')' || c == ',') c = ' ';
    std::istringstream in(cleaned);
    std::string tok;
    while (in >> tok) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        out.push_back(*end == '\0' ? v : std::nan(""));
    }
    return out;
}

// The name of numbered data file i from a pattern such as "quarter.%d" or "slice%03d.raw". The
// pattern comes from the file, so it is never handed to printf: only one %d (with an optional
// zero flag and width) and %% are accepted.
std::string formatDataFileName(const std::string& pattern, long i, const std::string& path) {
    std::string out;
    bool used = false;
    for (std::size_t k = 0; k < pattern.size(); ++k) {
        if (pattern[k] != '%') {
            out += pattern[k];
            continue;
        }
        if (k + 1 < pattern.size() && pattern[k + 1] == '%') {
            out += '%';
            ++k;
            continue;
        }
        std::size_t j = k + 1;
        const bool zero = j < pattern.size() && pattern[j] == '0';
        int width = 0;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
            width = width * 10 + (pattern[j++] - '0');
        if (used || j >= pattern.size() || pattern[j] != 'd')
            throw InputError(path + ": NRRD data file pattern \"" + pattern + "\" is not a name with one %d");
        std::string number = std::to_string(std::labs(i));
        while (int(number.size()) < width - (i < 0 ? 1 : 0)) number.insert(number.begin(), zero ? '0' : ' ');
        out += (i < 0 ? "-" : "") + number;
        used = true;
        k = j;
    }
    if (!used) throw InputError(path + ": NRRD data file pattern \"" + pattern + "\" has no %d");
    return out;
}

}  // namespace

NrrdHeader parseNrrdHeader(const std::string& text, const std::string& path, bool anyEncoding) {
    if (text.rfind("NRRD000", 0) != 0) throw InputError(path + ": not a NRRD file (no NRRD magic)");
    NrrdHeader h;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    h.headerBytes = line.size() + 1;
    bool haveSizes = false, haveDirections = false, dataListFollows = false;
    int dimension = 0, sizeCount = 0;
    std::string dataFile, firstKind;
    while (std::getline(in, line)) {
        h.headerBytes += line.size() + 1;
        if (dataListFollows) {
            if (trim(line).empty()) break;
            h.dataFiles.push_back(trim(line));
            continue;
        }
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) break;  // end of header
        if (line[0] == '#') continue;
        const auto kv = line.find(":=");
        if (kv != std::string::npos) {  // key/value pairs
            h.keyValues[trim(line.substr(0, kv))] = trim(line.substr(kv + 2));
            continue;
        }
        const auto sep = line.find(": ");
        if (sep == std::string::npos) throw InputError(path + ": malformed NRRD header line \"" + line + "\"");
        const std::string key = trim(line.substr(0, sep));
        const std::string value = trim(line.substr(sep + 2));
        if (key == "dimension") {
            const long d = std::strtol(value.c_str(), nullptr, 10);
            dimension = d == 3 || d == 4 ? int(d) : 0;  // others are refused below
        } else if (key == "type") {
            h.type = canonicalType(value);
            if (h.type.empty()) throw InputError(path + ": NRRD voxel type \"" + value + "\" is not supported");
        } else if (key == "sizes") {
            auto v = numbersIn(value);
            if (v.size() != 3 && v.size() != 4) throw InputError(path + ": only 3-dimensional NRRD volumes are supported");
            sizeCount = int(v.size());
            if (v.size() == 4) {
                if (!(v[0] >= 1 && v[0] <= 256)) throw InputError(path + ": NRRD sizes \"" + value + "\" are not valid");
                h.layers = int(v[0]);
                v.erase(v.begin());
            }
            for (int a = 0; a < 3; ++a) {
                if (!(v[a] >= 1 && v[a] <= 1e6)) throw InputError(path + ": NRRD sizes \"" + value + "\" are not valid");
                h.sizes[a] = int(v[a]);
            }
            haveSizes = true;
        } else if (key == "kinds") {
            std::istringstream k(value);
            k >> firstKind;
        } else if (key == "spacings") {
            auto v = numbersIn(value);
            if (v.size() == 4) v.erase(v.begin());  // the list axis has no spacing
            if (v.size() != 3) throw InputError(path + ": NRRD spacings need 3 values");
            for (int a = 0; a < 3; ++a) h.spacing[a] = v[a];
        } else if (key == "space directions") {
            const std::string spatial = value.rfind("none", 0) == 0 ? value.substr(4) : value;  // list axis
            const auto v = numbersIn(spatial);
            if (v.size() != 9) throw InputError(path + ": NRRD space directions need three 3-vectors");
            for (int a = 0; a < 3; ++a) {
                const Vec3 axis{v[3 * a], v[3 * a + 1], v[3 * a + 2]};
                h.spacing[a] = length(axis);
                if (!(h.spacing[a] > 0)) throw InputError(path + ": NRRD space direction " + std::to_string(a) + " is zero");
                const Vec3 u = axis / h.spacing[a];
                for (int r = 0; r < 3; ++r) h.direction.m[r][a] = u[r];
            }
            haveDirections = true;
        } else if (key == "space origin") {
            const auto v = numbersIn(value);
            if (v.size() != 3) throw InputError(path + ": NRRD space origin needs 3 values");
            h.origin = {v[0], v[1], v[2]};
        } else if (key == "space") {
            h.rasSpace = value == "right-anterior-superior" || value == "RAS" ||
                         value == "scanner-xyz" || value == "3D-right-handed";
        } else if (key == "endian") {
            h.bigEndian = value == "big";
        } else if (key == "encoding") {
            h.encoding = value == "gz" ? "gzip" : value;
            if (!anyEncoding && h.encoding != "raw" && h.encoding != "gzip")
                throw InputError(path + ": NRRD encoding \"" + value + "\" is not supported (raw, gzip)");
        } else if (key == "data file" || key == "datafile") {
            dataFile = value;
        }
    }
    const bool layered = dimension == 4 && sizeCount == 4 && (firstKind == "list" || firstKind == "vector");
    if (dimension != 3 && !layered)
        throw InputError(path + ": only 3-dimensional NRRD volumes (or a list of them, as Slicer's "
                                "segmentation layers) are supported");
    if (haveSizes && sizeCount != dimension)
        throw InputError(path + ": NRRD sizes do not match its dimension " + std::to_string(dimension));
    if (!haveSizes || h.type.empty() || h.encoding.empty())
        throw InputError(path + ": NRRD header lacks sizes, type or encoding");
    (void)haveDirections;
    for (int a = 0; a < 3; ++a)
        if (!(h.spacing[a] > 0) || !std::isfinite(h.spacing[a]))
            throw InputError(path + ": NRRD spacing along axis " + std::to_string(a) + " is not positive");
    if (!dataFile.empty()) {
        // "LIST" (names follow), a printf pattern "name.%d min max step [dim]", or one file name.
        if (dataFile == "LIST") {
            dataListFollows = true;
            while (std::getline(in, line))
                if (!trim(line).empty()) h.dataFiles.push_back(trim(line));
        } else if (dataFile.find('%') != std::string::npos) {
            std::istringstream f(dataFile);
            std::string pattern;
            long first = 0, last = 0, step = 1;
            f >> pattern >> first >> last >> step;
            if (!f || step == 0 || std::abs(last - first) / std::abs(step) > 100000)
                throw InputError(path + ": NRRD data file pattern \"" + dataFile + "\" is not valid");
            for (long i = first; step > 0 ? i <= last : i >= last; i += step)
                h.dataFiles.push_back(formatDataFileName(pattern, i, path));
        } else {
            h.dataFiles.push_back(dataFile);
        }
    }
    return h;
}

namespace {

std::string readAll(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open the file");
    return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::string gunzip(const std::string& data, std::size_t expected, const std::string& path) {
    std::string out(expected, '\0');
    z_stream z{};
    if (inflateInit2(&z, 15 + 32) != Z_OK) throw InputError(path + ": cannot start gzip decoding");
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = uInt(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = uInt(out.size());
    const int rc = inflate(&z, Z_FINISH);
    const std::size_t produced = z.total_out;
    inflateEnd(&z);
    if ((rc != Z_STREAM_END && rc != Z_BUF_ERROR && rc != Z_OK) || produced < expected)
        throw InputError(path + ": the gzip-compressed voxel data is damaged or too short");
    return out;
}

}  // namespace

NrrdHeader checkNrrdGeometry(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open the file");
    std::string header, line;
    while (std::getline(f, line) && header.size() < (1u << 20)) {
        header += line + "\n";
        if (line.empty() || line == "\r") break;
    }
    return parseNrrdHeader(header, path, true);
}

namespace {

// Header, LPS grid and every value of a NRRD file (layer fastest, then i, j, k), decoded to doubles.
struct DecodedNrrd {
    NrrdHeader header;
    Grid grid;
    std::vector<double> values;
};

DecodedNrrd decodeNrrd(const std::string& path) {
    const std::string file = readAll(path);
    const auto headerEnd = file.find("\n\n");
    DecodedNrrd d;
    d.header = parseNrrdHeader(file.substr(0, headerEnd == std::string::npos ? file.size() : headerEnd + 2), path);
    const NrrdHeader& h = d.header;
    d.grid.dims = h.sizes;
    d.grid.spacing = h.spacing;
    d.grid.origin = h.origin;
    d.grid.direction = h.direction;
    if (h.rasSpace) {  // RAS -> LPS: negate x and y of origin and directions
        d.grid.origin.x = -d.grid.origin.x;
        d.grid.origin.y = -d.grid.origin.y;
        for (int c = 0; c < 3; ++c) {
            d.grid.direction.m[0][c] = -d.grid.direction.m[0][c];
            d.grid.direction.m[1][c] = -d.grid.direction.m[1][c];
        }
    }
    if (double(h.sizes[0]) * h.sizes[1] * h.sizes[2] * h.layers > double(kMaxVoxels))
        throw InputError(path + ": the NRRD header claims more voxels than this program accepts");
    const std::size_t count = d.grid.voxelCount() * std::size_t(h.layers);
    const std::size_t bytes = count * std::size_t(h.bytesPerVoxel());

    std::string data;
    if (h.dataFiles.empty()) {
        if (headerEnd == std::string::npos) throw InputError(path + ": the NRRD file holds no voxel data");
        data = file.substr(headerEnd + 2);
    } else {
        const fs::path dir = fs::path(path).parent_path();
        for (const std::string& name : h.dataFiles) {
            const fs::path p = fs::path(name).is_absolute() ? fs::path(name) : dir / name;
            data += readAll(p.string());
            if (data.size() > bytes * 4 + (1u << 20)) break;  // never read far more than needed
        }
    }
    if (h.encoding == "gzip") data = gunzip(data, bytes, path);
    if (data.size() < bytes)
        throw InputError(path + ": the voxel data is truncated (" + std::to_string(data.size()) + " of " +
                         std::to_string(bytes) + " bytes)");
    // Raw data may be preceded by a skipped header; NRRD puts the voxels at the end.
    const unsigned char* p = reinterpret_cast<const unsigned char*>(data.data()) + (data.size() - bytes);

    d.values.resize(count);
    const int n = h.bytesPerVoxel();
    for (std::size_t i = 0; i < count; ++i, p += n) {
        unsigned char b[8];
        for (int k = 0; k < n; ++k) b[k] = p[h.bigEndian ? n - 1 - k : k];
        double value = 0;
        if (h.type == "int8") value = int8_t(b[0]);
        else if (h.type == "uint8") value = b[0];
        else if (h.type == "int16") { int16_t x; std::memcpy(&x, b, 2); value = x; }
        else if (h.type == "uint16") { uint16_t x; std::memcpy(&x, b, 2); value = x; }
        else if (h.type == "int32") { int32_t x; std::memcpy(&x, b, 4); value = x; }
        else if (h.type == "uint32") { uint32_t x; std::memcpy(&x, b, 4); value = x; }
        else if (h.type == "float") { float x; std::memcpy(&x, b, 4); value = std::isfinite(x) ? x : 0; }
        else { double x; std::memcpy(&x, b, 8); value = std::isfinite(x) ? x : 0; }
        d.values[i] = value;
    }
    return d;
}

}  // namespace

Volume readNrrd(const std::string& path) {
    const DecodedNrrd d = decodeNrrd(path);
    if (d.header.layers != 1)
        throw InputError(path + ": holds " + std::to_string(d.header.layers) + " volumes; open one volume at a time");
    Volume v;
    v.grid = d.grid;
    v.voxels.resize(d.values.size());
    for (std::size_t i = 0; i < d.values.size(); ++i)
        v.voxels[i] = int16_t(std::lround(std::clamp(d.values[i], -32768.0, 32767.0)));
    v.study.sourcePath = path;
    return v;
}

NrrdLabelLayers readNrrdLabelLayers(const std::string& path) {
    const DecodedNrrd d = decodeNrrd(path);
    NrrdLabelLayers out;
    out.grid = d.grid;
    out.header = d.header;
    const std::size_t layers = std::size_t(d.header.layers), count = d.grid.voxelCount();
    out.layers.assign(layers, std::vector<uint16_t>(count, 0));
    for (std::size_t n = 0; n < count; ++n)
        for (std::size_t l = 0; l < layers; ++l) {
            const double v = d.values[n * layers + l];
            if (!(v >= 0 && v <= 65535 && v == std::floor(v)))
                throw InputError(path + ": voxel " + std::to_string(n) + " holds " + std::to_string(v) +
                                 ", not a label value (a whole number from 0 to 65535)");
            out.layers[l][n] = uint16_t(v);
        }
    return out;
}

}  // namespace cv::io
