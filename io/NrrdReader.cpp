#include "io/NrrdReader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/BoundedFile.h"
#include "core/Error.h"
#include "core/FreshMemory.h"
#include "core/Text.h"
#include "io/ImageHeaders.h"
#include "io/LabelValues.h"

namespace clearview::io {

namespace fs = std::filesystem;

int NrrdHeader::bytesPerVoxel() const {
    if (type == "int8" || type == "uint8")
        return 1;
    if (type == "int16" || type == "uint16")
        return 2;
    if (type == "int32" || type == "uint32" || type == "float")
        return 4;
    if (type == "double")
        return 8;
    return 0;
}

bool NrrdHeader::oriented() const {
    static const char* kPatientSpaces[] = {"right-anterior-superior",
                                           "RAS",
                                           "left-anterior-superior",
                                           "LAS",
                                           "left-posterior-superior",
                                           "LPS",
                                           "right-anterior-superior-time",
                                           "RAST",
                                           "left-anterior-superior-time",
                                           "LAST",
                                           "left-posterior-superior-time",
                                           "LPST",
                                           "scanner-xyz",
                                           "scanner-xyz-time"};
    return spaceDirections && std::find(std::begin(kPatientSpaces), std::end(kPatientSpaces),
                                        space) != std::end(kPatientSpaces);
}

std::string nrrdOrientationNotice(const NrrdHeader& h, const std::string& path) {
    if (h.oriented())
        return {};
    std::string why;
    if (h.space.empty())
        why = "the NRRD header names no patient space (no \"space\" field)";
    else if (!h.spaceDirections)
        why = "the NRRD header gives no \"space directions\"";
    else
        why = "the NRRD space \"" + h.space.substr(0, 40) + "\" is not a patient space";
    return orientationUnknown(path, why);
}

namespace {

std::string canonicalType(const std::string& t) {
    static const std::pair<const char*, const char*> names[] = {
        {"signed char", "int8"}, {"int8", "int8"},           {"int8_t", "int8"},
        {"char", "int8"},        {"uchar", "uint8"},         {"unsigned char", "uint8"},
        {"uint8", "uint8"},      {"uint8_t", "uint8"},       {"short", "int16"},
        {"short int", "int16"},  {"signed short", "int16"},  {"int16", "int16"},
        {"int16_t", "int16"},    {"ushort", "uint16"},       {"unsigned short", "uint16"},
        {"uint16", "uint16"},    {"uint16_t", "uint16"},     {"int", "int32"},
        {"signed int", "int32"}, {"int32", "int32"},         {"int32_t", "int32"},
        {"uint", "uint32"},      {"unsigned int", "uint32"}, {"uint32", "uint32"},
        {"uint32_t", "uint32"},  {"float", "float"},         {"double", "double"}};
    for (const auto& [from, to] : names)
        if (t == from)
            return to;
    return {};
}

// The numbers of a NRRD field, its vectors "(1,0,0)" read as plain numbers.
std::vector<double> nrrdNumbers(const std::string& s) {
    std::string cleaned = s;
    for (char& c : cleaned)
        if (c == '(' || c == ')' || c == ',')
            c = ' ';
    return numbersIn(cleaned);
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
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) &&
               width < 100)
            width = width * 10 + (pattern[j++] - '0');
        if (used || j >= pattern.size() || pattern[j] != 'd')
            throw InputError(path + ": NRRD data file pattern \"" + pattern +
                             "\" is not a name with one %d");
        std::string number = std::to_string(std::labs(i));
        while (int(number.size()) < width - (i < 0 ? 1 : 0))
            number.insert(number.begin(), zero ? '0' : ' ');
        out += (i < 0 ? "-" : "") + number;
        used = true;
        k = j;
    }
    if (!used)
        throw InputError(path + ": NRRD data file pattern \"" + pattern + "\" has no %d");
    return out;
}

}  // namespace

NrrdHeader parseNrrdHeader(const std::string& text, const std::string& path, bool anyEncoding) {
    if (text.rfind("NRRD000", 0) != 0)
        throw InputError(path + ": not a NRRD file (no NRRD magic)");
    NrrdHeader h;
    std::istringstream in(text);
    std::string line;
    std::getline(in, line);
    h.headerBytes = line.size() + 1;
    bool haveSizes = false, dataListFollows = false;
    int dimension = 0, sizeCount = 0, lineNo = 1;
    std::string dataFile, firstKind;
    while (std::getline(in, line)) {
        h.headerBytes += line.size() + 1;
        ++lineNo;
        if (line.size() > 65536)
            throw InputError(path + ": NRRD header line " + std::to_string(lineNo) + " is " +
                             std::to_string(line.size()) +
                             " characters long; a header line holds at most 65536");
        if (dataListFollows) {
            if (trim(line).empty())
                break;
            if (h.dataFiles.size() >= 100000)
                throw InputError(path + ": the NRRD header lists more than 100000 data files");
            h.dataFiles.push_back(trim(line));
            continue;
        }
        if (!line.empty() && line.back() == '\r')
            line.pop_back();
        if (line.empty())
            break;  // end of header
        if (line[0] == '#')
            continue;
        const auto kv = line.find(":=");
        if (kv != std::string::npos) {  // key/value pairs
            h.keyValues[trim(line.substr(0, kv))] = trim(line.substr(kv + 2));
            continue;
        }
        const auto sep = line.find(": ");
        if (sep == std::string::npos)
            throw InputError(path + ": malformed NRRD header line " + std::to_string(lineNo) +
                             " \"" + line.substr(0, 80) + "\"");
        const std::string key = trim(line.substr(0, sep));
        const std::string value = trim(line.substr(sep + 2));
        if (key == "dimension") {
            const long d = std::strtol(value.c_str(), nullptr, 10);
            dimension = d == 3 || d == 4 ? int(d) : 0;  // others are refused below
        } else if (key == "type") {
            h.type = canonicalType(value);
            if (h.type.empty())
                throw InputError(path + ": NRRD voxel type \"" + value.substr(0, 40) +
                                 "\" is not supported");
        } else if (key == "sizes") {
            auto v = nrrdNumbers(value);
            if (v.size() != 3 && v.size() != 4)
                throw InputError(path + ": only 3-dimensional NRRD volumes are supported");
            sizeCount = int(v.size());
            if (v.size() == 4) {
                if (!(v[0] >= 1 && v[0] <= 256) || v[0] != std::floor(v[0]))
                    throw InputError(path + ": NRRD sizes \"" + value.substr(0, 80) +
                                     "\" are not valid");
                h.layers = int(v[0]);
                v.erase(v.begin());
            }
            for (int a = 0; a < 3; ++a) {
                if (!(v[a] >= 1 && v[a] <= 1e6) || v[a] != std::floor(v[a]))
                    throw InputError(path + ": NRRD sizes \"" + value.substr(0, 80) +
                                     "\" are not valid");
                h.sizes[a] = int(v[a]);
            }
            haveSizes = true;
        } else if (key == "kinds") {
            std::istringstream k(value);
            k >> firstKind;
        } else if (key == "spacings") {
            auto v = nrrdNumbers(value);
            if (v.size() == 4)
                v.erase(v.begin());  // the list axis has no spacing
            if (v.size() != 3)
                throw InputError(path + ": NRRD spacings need 3 values");
            for (int a = 0; a < 3; ++a)
                h.spacing[a] = v[a];
        } else if (key == "space directions") {
            h.spaceDirections = true;
            const std::string spatial =
                value.rfind("none", 0) == 0 ? value.substr(4) : value;  // list axis
            const auto v = nrrdNumbers(spatial);
            if (v.size() != 9)
                throw InputError(path + ": NRRD space directions need three 3-vectors");
            for (int a = 0; a < 3; ++a) {
                const std::size_t first = 3 * std::size_t(a);
                const Vec3 axis{v[first], v[first + 1], v[first + 2]};
                h.spacing[a] = length(axis);
                if (!(h.spacing[a] > 0) || !std::isfinite(h.spacing[a]))
                    throw InputError(path + ": NRRD space direction " + std::to_string(a) +
                                     " is zero or not a number");
                const Vec3 u = axis / h.spacing[a];
                for (int r = 0; r < 3; ++r)
                    h.direction.m[r][a] = u[r];
            }
        } else if (key == "space origin") {
            const auto v = nrrdNumbers(value);
            if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) ||
                !std::isfinite(v[2]))
                throw InputError(path + ": NRRD space origin needs 3 numbers");
            h.origin = {v[0], v[1], v[2]};
        } else if (key == "space") {
            h.space = value;
            h.rasSpace = value.rfind("right-anterior-superior", 0) == 0 ||
                         value.rfind("RAS", 0) == 0 || value.rfind("scanner-xyz", 0) == 0 ||
                         value == "3D-right-handed";
        } else if (key == "endian") {
            h.bigEndian = value == "big";
        } else if (key == "encoding") {
            h.encoding = value == "gz" ? "gzip" : value;
            if (!anyEncoding && h.encoding != "raw" && h.encoding != "gzip")
                throw InputError(path + ": NRRD encoding \"" + value.substr(0, 40) +
                                 "\" is not supported (raw, gzip)");
        } else if (key == "byte skip" || key == "byteskip") {
            char* end = nullptr;
            const long long v = std::strtoll(value.c_str(), &end, 10);
            if (end == value.c_str() || *end != '\0' || v < -1 || v > (1ll << 50))
                throw InputError(path + ": NRRD byte skip \"" + value.substr(0, 40) +
                                 "\" is not a byte count");
            h.byteSkip = v;
        } else if (key == "line skip" || key == "lineskip") {
            char* end = nullptr;
            const long v = std::strtol(value.c_str(), &end, 10);
            if (end == value.c_str() || *end != '\0' || v < 0 || v > 100000)
                throw InputError(path + ": NRRD line skip \"" + value.substr(0, 40) +
                                 "\" is not a line count");
            h.lineSkip = v;
        } else if (key == "data file" || key == "datafile") {
            // "LIST [subdim]": the names follow, one a line, to the end of the header.
            if (value == "LIST" || value.rfind("LIST ", 0) == 0)
                dataListFollows = true;
            else
                dataFile = value;
        }
    }
    const bool layered =
        dimension == 4 && sizeCount == 4 && (firstKind == "list" || firstKind == "vector");
    if (dimension != 3 && !layered)
        throw InputError(path +
                         ": only 3-dimensional NRRD volumes (or a list of them, as Slicer's "
                         "segmentation layers) are supported");
    if (haveSizes && sizeCount != dimension)
        throw InputError(path + ": NRRD sizes do not match its dimension " +
                         std::to_string(dimension));
    if (!haveSizes || h.type.empty() || h.encoding.empty())
        throw InputError(path + ": NRRD header lacks sizes, type or encoding");
    for (int a = 0; a < 3; ++a)
        if (!(h.spacing[a] > 0) || !std::isfinite(h.spacing[a]))
            throw InputError(path + ": NRRD spacing along axis " + std::to_string(a) +
                             " is not positive");
    if (dataListFollows && h.dataFiles.empty())
        throw InputError(path + ": the NRRD header's LIST of data files is empty");
    if (!dataFile.empty()) {
        // A printf pattern "name.%d min max step [dim]", or one file name.
        if (dataFile.find('%') != std::string::npos) {
            std::istringstream f(dataFile);
            std::string pattern;
            long first = 0, last = 0, step = 1;
            f >> pattern >> first >> last >> step;
            if (!f || step == 0 || std::labs(first) > 1000000000 || std::labs(last) > 1000000000 ||
                std::labs(last - first) / std::labs(step) > 100000 || (last - first) / step < 0)
                throw InputError(path + ": NRRD data file pattern \"" + dataFile.substr(0, 80) +
                                 "\" is not valid");
            for (long i = first; step > 0 ? i <= last : i >= last; i += step)
                h.dataFiles.push_back(formatDataFileName(pattern, i, path));
        } else {
            h.dataFiles.push_back(dataFile);
        }
    }
    if (h.byteSkip == -1 && h.encoding != "raw")
        throw InputError(
            path + ": NRRD byte skip -1 (data at the end) is only possible with raw encoding");
    return h;
}

namespace {

// The header text of a NRRD file: up to its first blank line (attached data follow it) or the end
// of a detached header. At most kMaxHeaderBytes are read.
std::string nrrdHeaderText(const std::string& path) {
    InputFile f(path, "a NRRD file");
    std::string head = f.readHead(std::size_t(std::min<std::uint64_t>(f.size(), kMaxHeaderBytes)));
    const auto blank = head.find("\n\n"), blankCr = head.find("\n\r\n");
    const auto end = std::min(blank == std::string::npos ? std::string::npos : blank + 2,
                              blankCr == std::string::npos ? std::string::npos : blankCr + 3);
    if (end != std::string::npos)
        return head.substr(0, end);
    if (f.size() > head.size())
        throw InputError(path + ": the NRRD header has no end within its first " +
                         byteSize(kMaxHeaderBytes) + " (no blank line before the data)");
    return head;
}

VoxelType voxelTypeOf(const std::string& t) {
    if (t == "int8")
        return VoxelType::Int8;
    if (t == "uint8")
        return VoxelType::UInt8;
    if (t == "int16")
        return VoxelType::Int16;
    if (t == "uint16")
        return VoxelType::UInt16;
    if (t == "int32")
        return VoxelType::Int32;
    if (t == "uint32")
        return VoxelType::UInt32;
    if (t == "float")
        return VoxelType::Float32;
    return VoxelType::Float64;
}

// Where the data of `file` start after `lines` lines (NRRD "line skip"), from byte `from`.
std::uint64_t afterLines(const std::string& file, std::uint64_t from, long lines,
                         const std::string& path) {
    if (lines <= 0)
        return from;
    InputFile f(file, "a data file of " + path);
    f.seek(from);
    std::vector<char> buf(1 << 16);
    std::uint64_t at = from;
    long seen = 0;
    while (at - from < (std::uint64_t(16) << 20)) {
        const std::size_t got = f.read(buf.data(), buf.size());
        if (got == 0)
            break;
        for (std::size_t k = 0; k < got; ++k)
            if (buf[k] == '\n' && ++seen == lines)
                return at + k + 1;
        at += got;
    }
    throw InputError(path + ": its data file " + file + " does not hold the " +
                     std::to_string(lines) + " lines its header says to skip");
}

}  // namespace

NrrdHeader checkNrrdGeometry(const std::string& path) {
    NrrdHeader h = parseNrrdHeader(nrrdHeaderText(path), path, true);
    std::vector<std::string> resolved;
    for (const std::string& name : h.dataFiles)
        resolved.push_back(dataFileBeside(path, name));
    if (h.encoding == "raw" || h.encoding == "gzip") {
        checkVoxelParts(nrrdVoxelData(h, path), path,
                        false);  // sizes: once the budget allows the read
    } else {
        for (const std::string& f : resolved)
            checkInputFile(f, "a data file of " + path);
    }
    return h;
}

Grid nrrdGrid(const NrrdHeader& h) {
    Grid g;
    g.dims = h.sizes;
    g.spacing = h.spacing;
    g.origin = h.origin;
    g.direction = h.direction;
    if (!h.oriented()) {
        g.direction = Mat3::identity();
        return g;
    }
    // RAS -> LPS: x and y of the origin and directions negated; LAS -> LPS: y.
    const bool las =
        h.space.rfind("left-anterior-superior", 0) == 0 || h.space.rfind("LAS", 0) == 0;
    for (int r = 0; r < 2; ++r) {
        if (!(h.rasSpace || (las && r == 1)))
            continue;
        g.origin[r] = -g.origin[r];
        for (int c = 0; c < 3; ++c)
            g.direction.m[std::size_t(r)][std::size_t(c)] =
                -g.direction.m[std::size_t(r)][std::size_t(c)];
    }
    return g;
}

VoxelData nrrdVoxelData(const NrrdHeader& h, const std::string& path) {
    if (h.encoding != "raw" && h.encoding != "gzip")
        throw InputError(path + ": NRRD encoding \"" + h.encoding +
                         "\" is not supported (raw, gzip)");
    VoxelData d;
    d.dims = {std::size_t(h.sizes[0]), std::size_t(h.sizes[1]), std::size_t(h.sizes[2])};
    d.layers = std::size_t(h.layers);
    d.type = voxelTypeOf(h.type);
    d.bigEndian = h.bigEndian;
    auto part = [&](const std::string& file, std::uint64_t start) {
        VoxelPart p;
        p.file = file;
        p.offset = afterLines(file, start, h.lineSkip, path) +
                   std::uint64_t(std::max<long long>(h.byteSkip, 0));
        p.fromEnd = h.byteSkip == -1;
        p.encoding =
            h.encoding == "gzip" ? VoxelPart::Encoding::Compressed : VoxelPart::Encoding::Raw;
        return p;
    };
    if (h.dataFiles.empty()) {
        d.parts.push_back(part(path, h.headerBytes));
    } else {
        if (h.byteSkip == -1 && h.dataFiles.size() > 1)
            throw InputError(
                path +
                ": NRRD byte skip -1 with several data files, which this program does not read");
        for (const std::string& name : h.dataFiles)
            d.parts.push_back(part(dataFileBeside(path, name), 0));
    }
    return d;
}

namespace {

Volume readNrrdVolume(const std::string& path, std::size_t budgetBytes,
                      const std::function<bool(double)>& progress) {
    const NrrdHeader h = checkNrrdGeometry(path);
    if (h.layers != 1)
        throw InputError(path + ": holds " + std::to_string(h.layers) +
                         " volumes; open one volume at a time");
    const VoxelData data = nrrdVoxelData(h, path);
    checkReadAllowance(path, {double(h.sizes[0]), double(h.sizes[1]), double(h.sizes[2])}, 1,
                       sizeof(int16_t), budgetBytes);
    checkVoxelParts(data, path);
    Volume v;
    v.grid = nrrdGrid(h);
    if (const std::string notice = nrrdOrientationNotice(h, path); !notice.empty()) {
        v.orientationKnown = false;
        v.warnings.push_back(notice);
    }
    v.voxels = freshVector<int16_t>(data.values());
    Int16Converter convert(v.voxels);
    decodeVoxels(data, path, std::ref(convert), progress);
    if (const std::string clipped = convert.finish(path, data.dims); !clipped.empty())
        v.warnings.push_back(clipped);
    v.study.sourcePath = path;
    return v;
}

NrrdLabelLayers readNrrdLayers(const std::string& path, std::size_t budgetBytes,
                               const std::function<bool(double)>& progress) {
    const NrrdHeader h = checkNrrdGeometry(path);
    const VoxelData data = nrrdVoxelData(h, path);
    checkReadAllowance(path, {double(h.sizes[0]), double(h.sizes[1]), double(h.sizes[2])},
                       double(h.layers), sizeof(uint16_t), budgetBytes);
    checkVoxelParts(data, path);
    NrrdLabelLayers out;
    out.grid = nrrdGrid(h);
    out.header = h;
    const std::size_t layers = std::size_t(h.layers), count = out.grid.voxelCount();
    out.layers.resize(layers);
    for (std::vector<uint16_t>& layer : out.layers)
        layer = freshVector<uint16_t>(count);
    LabelCheck check;
    decodeVoxels(
        data, path,
        [&](const double* values, std::size_t n, std::size_t first) {
            if (first + n > count * layers)
                throw InputError(path + ": more values than voxels (internal error)");
            for (std::size_t k = 0; k < n; ++k) {
                const std::size_t at = first + k;
                out.layers[at % layers][at / layers] = check.take(values[k], at);
            }
        },
        progress);
    check.finish(path, data.dims, layers);
    return out;
}

}  // namespace

Volume readNrrd(const std::string& path, std::size_t budgetBytes,
                const std::function<bool(double)>& progress) {
    return readingFile(path, [&] { return readNrrdVolume(path, budgetBytes, progress); });
}

NrrdLabelLayers readNrrdLabelLayers(const std::string& path, std::size_t budgetBytes,
                                    const std::function<bool(double)>& progress) {
    return readingFile(path, [&] { return readNrrdLayers(path, budgetBytes, progress); });
}

}  // namespace clearview::io
