#include "io/ImageHeaders.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>

#include "core/BoundedFile.h"
#include "core/Error.h"

namespace clearview::io {

namespace {

std::string number(double v) {
    char s[40];
    std::snprintf(s, sizeof s, "%.6g", v);
    return s;
}

std::string trim(const std::string& s) {
    const auto a = s.find_first_not_of(" \t\r\n");
    const auto b = s.find_last_not_of(" \t\r\n");
    return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// The printable start of a value from a header, for messages.
std::string shown(const std::string& s) {
    std::string out;
    for (char c : s.substr(0, 60))
        out += (c >= 32 && c < 127) ? c : '?';
    return s.size() > 60 ? out + "..." : out;
}

// Whitespace-separated numbers; NaN for a token that is not one.
std::vector<double> numbersIn(const std::string& s) {
    std::vector<double> out;
    std::istringstream in(s);
    std::string tok;
    while (in >> tok && out.size() < 1000) {
        char* end = nullptr;
        const double v = std::strtod(tok.c_str(), &end);
        out.push_back(end != tok.c_str() && *end == '\0' ? v : std::nan(""));
    }
    return out;
}

// ---- NIfTI ----

struct Bytes {
    const std::string& b;
    bool swap;
    template <typename T>
    T at(std::size_t offset) const {
        unsigned char raw[sizeof(T)];
        std::memcpy(raw, b.data() + offset, sizeof(T));
        if (swap)
            std::reverse(raw, raw + sizeof(T));
        T v;
        std::memcpy(&v, raw, sizeof(T));
        return v;
    }
};

// NIfTI world (RAS) -> LPS: x and y negated.
NiftiPlacement toLps(int code, const Mat3& ras, Vec3 rasOffset) {
    NiftiPlacement p;
    p.code = code;
    p.matrix = ras;
    for (int c = 0; c < 3; ++c) {
        p.matrix.m[0][c] = -p.matrix.m[0][c];
        p.matrix.m[1][c] = -p.matrix.m[1][c];
    }
    p.offset = {-rasOffset.x, -rasOffset.y, rasOffset.z};
    return p;
}

}  // namespace

std::string orientationUnknown(const std::string& path, const std::string& why) {
    return "orientation unknown: assumed the file's axes run to the patient's left, posterior and "
           "superior (LPS); orientation letters are not drawn (" +
           path + ": " + why + ")";
}

NiftiHeader parseNiftiHeader(const std::string& bytes, const std::string& path, bool compressed) {
    if (bytes.size() < 4)
        throw InputError(path + ": not a NIfTI file (it is shorter than a NIfTI header)");
    int32_t sizeofHdr;
    std::memcpy(&sizeofHdr, bytes.data(), 4);
    bool swap = false;
    if (sizeofHdr != 348) {
        const uint32_t u = uint32_t(sizeofHdr);
        const int32_t swapped =
            int32_t((u >> 24) | ((u >> 8) & 0xff00) | ((u << 8) & 0xff0000) | (u << 24));
        if (swapped == 540 || sizeofHdr == 540)
            throw InputError(
                path + ": a NIfTI-2 file, which this program does not read (save it as NIfTI-1)");
        if (swapped != 348)
            throw InputError(
                path + ": not a NIfTI file (its header does not start with the NIfTI size 348)");
        swap = true;
    }
    if (bytes.size() < kNiftiHeaderBytes)
        throw InputError(path + ": the NIfTI header is cut short (" + std::to_string(bytes.size()) +
                         " of 348 bytes)");
    const Bytes b{bytes, swap};
    const std::string magic = bytes.substr(344, 4);
    if (magic == std::string("ni1\0", 4))
        throw InputError(
            path +
            ": the header of a NIfTI .hdr/.img pair; open a single-file NIfTI (.nii or .nii.gz)");
    if (magic != std::string("n+1\0", 4))
        throw InputError(path + ": not a NIfTI-1 file (no \"n+1\" mark; an old Analyze 7.5 file?)");

    NiftiHeader h;
    const int ndim = b.at<int16_t>(40);
    if (ndim < 1 || ndim > 7)
        throw InputError(path + ": NIfTI dimension count " + std::to_string(ndim) +
                         " is not 1 to 7");
    std::array<long, 8> dim{};
    for (int a = 1; a <= 7; ++a)
        dim[std::size_t(a)] = a <= ndim ? b.at<int16_t>(40 + 2 * std::size_t(a)) : 1;
    for (int a = 1; a <= ndim; ++a)
        if (dim[std::size_t(a)] < 1)
            throw InputError(path + ": NIfTI size " + std::to_string(dim[std::size_t(a)]) +
                             " along dimension " + std::to_string(a) + " is not a positive number");
    long volumes = 1;
    for (int a = 4; a <= 7; ++a)
        volumes *= dim[std::size_t(a)];
    if (volumes > 1)
        throw InputError(path + ": a " + std::to_string(ndim) + "-D NIfTI image holding " +
                         std::to_string(volumes) + " volumes (" + std::to_string(dim[1]) + "x" +
                         std::to_string(dim[2]) + "x" + std::to_string(dim[3]) +
                         " each: time points or channels); ClearView shows one 3-D volume. "
                         "Save the volume you want on its own");

    const int datatype = b.at<int16_t>(70), bitpix = b.at<int16_t>(72);
    struct TypeInfo {
        int code, bits;
        VoxelType type;
    };
    static const TypeInfo kTypes[] = {{2, 8, VoxelType::UInt8},     {4, 16, VoxelType::Int16},
                                      {8, 32, VoxelType::Int32},    {16, 32, VoxelType::Float32},
                                      {64, 64, VoxelType::Float64}, {256, 8, VoxelType::Int8},
                                      {512, 16, VoxelType::UInt16}, {768, 32, VoxelType::UInt32},
                                      {1024, 64, VoxelType::Int64}, {1280, 64, VoxelType::UInt64}};
    const TypeInfo* type = nullptr;
    for (const TypeInfo& t : kTypes)
        if (t.code == datatype)
            type = &t;
    if (!type) {
        std::string what = "voxel type code " + std::to_string(datatype);
        if (datatype == 128 || datatype == 2304)
            what = "colour (RGB) voxels";
        else if (datatype == 32 || datatype == 1792 || datatype == 2048)
            what = "complex-valued voxels";
        else if (datatype == 1)
            what = "1-bit voxels";
        else if (datatype == 1536)
            what = "128-bit floating-point voxels";
        throw InputError(path + ": the NIfTI image holds " + what +
                         "; ClearView reads one scalar value per voxel "
                         "(8- to 64-bit integers or floating point)");
    }
    if (bitpix != type->bits)
        throw InputError(path + ": the NIfTI header contradicts itself: voxel type " +
                         std::to_string(datatype) + " has " + std::to_string(type->bits) +
                         " bits, bitpix says " + std::to_string(bitpix));

    const char* axes[] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
        const double p = b.at<float>(76 + 4 * std::size_t(a + 1));
        // Axes beyond ndim carry no size; niftilib takes 1 mm for them.
        if (a + 1 > ndim) {
            h.pixdim[std::size_t(a)] = 1;
            continue;
        }
        if (!(p > 0) || !std::isfinite(p))
            throw InputError(path + ": the NIfTI voxel size along " + axes[a] + " (pixdim[" +
                             std::to_string(a + 1) + "]) is " + number(p) +
                             " mm, not a positive number");
        h.pixdim[std::size_t(a)] = p;
    }
    switch (b.at<uint8_t>(123) & 7) {
        case 1:
            h.unitMm = 1000;
            break;  // metres
        case 3:
            h.unitMm = 0.001;
            break;  // micrometres
        default:
            h.unitMm = 1;
            break;
    }

    const double voxOffset = b.at<float>(108);
    if (!std::isfinite(voxOffset) || voxOffset < 0 || voxOffset != std::floor(voxOffset) ||
        voxOffset > 1e15)
        throw InputError(path + ": the NIfTI data offset (vox_offset) " + number(voxOffset) +
                         " is not a byte offset");
    // Between the header and the data lie extensions, which niftilib reads whole: in a compressed
    // file nothing else bounds them.
    if (compressed && voxOffset > 352 + double(kMaxNiftiExtensionBytes))
        throw InputError(path + ": the NIfTI data offset (vox_offset) " + number(voxOffset) +
                         " leaves " + byteSize(std::uint64_t(voxOffset - 352)) +
                         " for header extensions, more than the " +
                         byteSize(kMaxNiftiExtensionBytes) + " this program reads");
    double slope = b.at<float>(112), inter = b.at<float>(116);
    if (!std::isfinite(slope) || slope == 0) {  // NIfTI: no scaling
        slope = 1;
        inter = 0;
    }
    if (!std::isfinite(inter))
        throw InputError(path + ": the NIfTI intercept (scl_inter) is not a number");

    // qform: quaternion, offset, qfac (pixdim[0]); as niftilib computes it.
    h.qform.code = b.at<int16_t>(252);
    h.sform.code = b.at<int16_t>(254);
    {
        double qb = b.at<float>(256), qc = b.at<float>(260), qd = b.at<float>(264);
        const Vec3 q{b.at<float>(268), b.at<float>(272), b.at<float>(276)};
        const double qfac = b.at<float>(76) < 0 ? -1 : 1;
        if (h.qform.code > 0) {
            if (!std::isfinite(qb) || !std::isfinite(qc) || !std::isfinite(qd) ||
                !std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
                throw InputError(path +
                                 ": the NIfTI qform placement holds values that are not numbers");
            double qa = 1 - (qb * qb + qc * qc + qd * qd);
            if (qa < 1e-7) {
                const double n = std::sqrt(qb * qb + qc * qc + qd * qd);
                qa = 0;
                if (n > 0) {
                    qb /= n;
                    qc /= n;
                    qd /= n;
                }
            } else {
                qa = std::sqrt(qa);
            }
            Mat3 r;
            r.m = {{{qa * qa + qb * qb - qc * qc - qd * qd, 2 * (qb * qc - qa * qd),
                     2 * (qb * qd + qa * qc)},
                    {2 * (qb * qc + qa * qd), qa * qa + qc * qc - qb * qb - qd * qd,
                     2 * (qc * qd - qa * qb)},
                    {2 * (qb * qd - qa * qc), 2 * (qc * qd + qa * qb),
                     qa * qa + qd * qd - qc * qc - qb * qb}}};
            const Vec3 s{h.pixdim[0] * h.unitMm, h.pixdim[1] * h.unitMm,
                         h.pixdim[2] * h.unitMm * qfac};
            h.qform = toLps(h.qform.code, r * Mat3::diagonal(s), q * h.unitMm);
        }
    }
    if (h.sform.code > 0) {
        Mat3 m;
        Vec3 o;
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c)
                m.m[std::size_t(r)][std::size_t(c)] =
                    b.at<float>(280 + 16 * std::size_t(r) + 4 * std::size_t(c)) * h.unitMm;
            o[r] = b.at<float>(280 + 16 * std::size_t(r) + 12) * h.unitMm;
        }
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (!std::isfinite(m.m[std::size_t(r)][std::size_t(c)]) || !std::isfinite(o[r]))
                    throw InputError(
                        path + ": the NIfTI sform placement holds values that are not numbers");
        const double det = determinant(m);
        if (!(std::abs(det) > 0) || !std::isfinite(det))
            throw InputError(
                path + ": the NIfTI sform placement is degenerate (its axes are zero or parallel)");
        h.sform = toLps(h.sform.code, m, o);
    }

    VoxelData& d = h.data;
    d.dims = {std::size_t(dim[1]), std::size_t(dim[2]), std::size_t(dim[3])};
    d.type = type->type;
    d.bigEndian =
        swap ? !(std::endian::native == std::endian::big) : std::endian::native == std::endian::big;
    d.slope = slope;
    d.intercept = inter;
    VoxelPart part;
    part.file = path;
    // niftilib reads a single-file NIfTI's data no earlier than just after the header.
    const std::uint64_t start = std::max<std::uint64_t>(std::uint64_t(voxOffset), 352);
    if (compressed) {
        part.encoding = VoxelPart::Encoding::Compressed;
        part.skipDecoded = start;
    } else {
        part.offset = start;
    }
    d.parts.push_back(part);
    return h;
}

double niftiPlacementDisagreementMm(const NiftiHeader& h) {
    if (h.qform.code <= 0 || h.sform.code <= 0)
        return 0;
    double worst = 0;
    const auto& d = h.data.dims;
    for (int n = 0; n < 8; ++n) {
        const Vec3 c{(n & 1) ? d[0] - 1.0 : 0.0, (n & 2) ? d[1] - 1.0 : 0.0,
                     (n & 4) ? d[2] - 1.0 : 0.0};
        const Vec3 a = h.qform.matrix * c + h.qform.offset, s = h.sform.matrix * c + h.sform.offset;
        worst = std::max(worst, length(a - s));
    }
    return worst;
}

// ---- MetaImage ----

MetaImageHeader parseMetaImageHeader(const std::string& text, const std::string& path) {
    MetaImageHeader h;
    std::map<std::string, std::string> fields;
    std::size_t pos = 0;
    std::string dataFile;
    bool haveDataFile = false;
    int lines = 0;
    while (pos < text.size() && !haveDataFile) {
        std::size_t eol = text.find('\n', pos);
        const bool last = eol == std::string::npos;
        if (last)
            eol = text.size();
        const std::string line = text.substr(pos, eol - pos);
        pos = last ? eol : eol + 1;
        if (++lines > 10000)
            throw InputError(path + ": the MetaImage header has no end (no ElementDataFile line)");
        const std::string t = trim(line);
        if (t.empty())
            continue;
        const auto sep = t.find_first_of("=:");
        if (sep == std::string::npos) {
            if (lines == 1)
                throw InputError(path +
                                 ": not a MetaImage file (its first line is not \"Key = Value\")");
            throw InputError(path + ": malformed MetaImage header line \"" + shown(t) + "\"");
        }
        const std::string key = trim(t.substr(0, sep)), value = trim(t.substr(sep + 1));
        if (key == "ElementDataFile") {
            dataFile = value;
            haveDataFile = true;
        } else {
            fields[key] = value;
        }
    }
    if (!haveDataFile)
        throw InputError(
            path + ": the MetaImage header has no ElementDataFile line (where its voxels are)");
    h.headerBytes = pos;
    auto field = [&](std::initializer_list<const char*> names) -> const std::string* {
        for (const char* n : names)
            if (auto it = fields.find(n); it != fields.end())
                return &it->second;
        return nullptr;
    };
    auto truth = [](const std::string& v) {
        std::string l = v;
        std::transform(l.begin(), l.end(), l.begin(),
                       [](unsigned char c) { return char(std::tolower(c)); });
        return l == "true" || l == "1" || l == "yes";
    };

    if (const auto* o = field({"ObjectType"}); o && *o != "Image")
        throw InputError(path + ": a MetaImage \"" + shown(*o) + "\" object, not an image");
    const std::string* nd = field({"NDims"});
    if (!nd)
        throw InputError(path + ": the MetaImage header lacks NDims");
    const std::vector<double> ndv = numbersIn(*nd);
    if (ndv.size() != 1 || !(ndv[0] >= 1 && ndv[0] <= 10) || ndv[0] != std::floor(ndv[0]))
        throw InputError(path + ": MetaImage NDims \"" + shown(*nd) +
                         "\" is not a dimension count from 1 to 10");
    const int ndims = int(ndv[0]);
    const std::string* ds = field({"DimSize"});
    if (!ds)
        throw InputError(path + ": the MetaImage header lacks DimSize");
    const std::vector<double> size = numbersIn(*ds);
    if (int(size.size()) != ndims)
        throw InputError(path + ": MetaImage DimSize \"" + shown(*ds) + "\" does not give " +
                         std::to_string(ndims) + " sizes");
    for (double s : size)
        if (!(s >= 1 && s <= 1e9) || s != std::floor(s))
            throw InputError(path + ": MetaImage DimSize \"" + shown(*ds) +
                             "\" holds a size that is not a positive whole number");
    double volumes = 1;
    for (int a = 3; a < ndims; ++a)
        volumes *= size[std::size_t(a)];
    if (volumes > 1)
        throw InputError(
            path + ": a " + std::to_string(ndims) + "-D MetaImage holding " + number(volumes) +
            " volumes; ClearView shows one 3-D volume. Save the volume you want on its own");
    h.data.dims = {std::size_t(size[0]), ndims > 1 ? std::size_t(size[1]) : 1,
                   ndims > 2 ? std::size_t(size[2]) : 1};

    if (const auto* sp = field({"ElementSpacing", "ElementSize"})) {
        const std::vector<double> v = numbersIn(*sp);
        if (int(v.size()) < std::min(ndims, 3))
            throw InputError(path + ": MetaImage ElementSpacing \"" + shown(*sp) +
                             "\" does not give " + std::to_string(ndims) + " values");
        const char* axes[] = {"x", "y", "z"};
        for (int a = 0; a < std::min(ndims, 3); ++a) {
            if (!(v[std::size_t(a)] > 0) || !std::isfinite(v[std::size_t(a)]))
                throw InputError(path + ": the MetaImage voxel spacing along " + axes[a] + " is " +
                                 number(v[std::size_t(a)]) + " mm (ElementSpacing \"" + shown(*sp) +
                                 "\"); a spacing must be a positive number");
            h.spacing[std::size_t(a)] = v[std::size_t(a)];
        }
    }
    if (const auto* m = field({"TransformMatrix", "Rotation", "Orientation"}))
        h.oriented = !m->empty();
    if (const auto* ch = field({"ElementNumberOfChannels"}); ch && trim(*ch) != "1")
        throw InputError(path + ": the MetaImage holds " + shown(*ch) +
                         " values per voxel (colour or vector data); "
                         "ClearView reads one scalar value per voxel");
    const std::string* et = field({"ElementType"});
    if (!et)
        throw InputError(path + ": the MetaImage header lacks ElementType");
    static const std::pair<const char*, VoxelType> kTypes[] = {
        {"MET_CHAR", VoxelType::Int8},       {"MET_UCHAR", VoxelType::UInt8},
        {"MET_SHORT", VoxelType::Int16},     {"MET_USHORT", VoxelType::UInt16},
        {"MET_INT", VoxelType::Int32},       {"MET_UINT", VoxelType::UInt32},
        {"MET_LONG", VoxelType::Int32},      {"MET_ULONG", VoxelType::UInt32},
        {"MET_LONG_LONG", VoxelType::Int64}, {"MET_ULONG_LONG", VoxelType::UInt64},
        {"MET_FLOAT", VoxelType::Float32},   {"MET_DOUBLE", VoxelType::Float64}};
    bool known = false;
    for (const auto& [name, t] : kTypes)
        if (*et == name) {
            h.data.type = t;
            known = true;
        }
    if (!known) {
        if (et->find("_ARRAY") != std::string::npos)
            throw InputError(path + ": the MetaImage holds several values per voxel (" +
                             shown(*et) + "); ClearView reads one");
        throw InputError(path + ": MetaImage ElementType \"" + shown(*et) +
                         "\" is not a voxel type this program reads");
    }
    if (const auto* bd = field({"BinaryData"}); bd && !truth(*bd))
        throw InputError(path +
                         ": the MetaImage stores its voxels as text (BinaryData = False), which "
                         "this program does not read");
    if (const auto* msb = field({"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}))
        h.data.bigEndian = truth(*msb);
    const bool compressed = [&] {
        const auto* c = field({"CompressedData"});
        return c && truth(*c);
    }();
    long long headerSize = 0;
    if (const auto* hs = field({"HeaderSize"})) {
        const std::vector<double> v = numbersIn(*hs);
        if (v.size() != 1 || !(v[0] >= -1 && v[0] <= 1e15) || v[0] != std::floor(v[0]))
            throw InputError(path + ": MetaImage HeaderSize \"" + shown(*hs) +
                             "\" is not a byte count");
        headerSize = (long long)v[0];
    }
    std::uint64_t compressedSize = 0;
    if (const auto* cs = field({"CompressedDataSize"})) {
        const std::vector<double> v = numbersIn(*cs);
        if (v.size() == 1 && v[0] >= 1 && v[0] <= 1e15)
            compressedSize = std::uint64_t(v[0]);
    }
    auto partFor = [&](const std::string& file) {
        VoxelPart p;
        p.file = file;
        p.offset = headerSize > 0 ? std::uint64_t(headerSize) : 0;
        p.fromEnd = headerSize == -1;
        if (compressed) {
            p.encoding = VoxelPart::Encoding::Compressed;
            p.length = compressedSize;
        }
        return p;
    };

    if (dataFile.empty())
        throw InputError(path + ": the MetaImage ElementDataFile is empty");
    const std::vector<std::string> words = [&] {
        std::vector<std::string> w;
        std::istringstream in(dataFile);
        std::string s;
        while (in >> s)
            w.push_back(s);
        return w;
    }();
    const std::size_t maxFiles = 100000;
    if (dataFile == "LOCAL") {
        h.local = true;
        VoxelPart p = partFor(path);
        p.offset += h.headerBytes;
        h.data.parts.push_back(p);
    } else if (!words.empty() && words[0] == "LIST") {
        if (compressed)
            throw InputError(path +
                             ": a compressed MetaImage with a LIST of data files, which this "
                             "program does not read");
        // The file names follow, one or more a line, to the end of the header.
        std::istringstream in(text.substr(pos));
        std::string name;
        while (in >> name) {
            if (h.data.parts.size() >= maxFiles)
                throw InputError(path + ": the MetaImage lists more than " +
                                 std::to_string(maxFiles) + " data files");
            h.data.parts.push_back(partFor(name));
        }
        if (h.data.parts.empty())
            throw InputError(path + ": the MetaImage LIST of data files is empty");
    } else if (dataFile.find('%') != std::string::npos) {
        if (compressed)
            throw InputError(path +
                             ": a compressed MetaImage with numbered data files, which this "
                             "program does not read");
        if (words.size() < 4)
            throw InputError(path + ": MetaImage data file pattern \"" + shown(dataFile) +
                             "\" lacks first, last and step numbers");
        char* e1 = nullptr;
        char* e2 = nullptr;
        char* e3 = nullptr;
        const long long first = std::strtoll(words[1].c_str(), &e1, 10),
                        last = std::strtoll(words[2].c_str(), &e2, 10),
                        step = std::strtoll(words[3].c_str(), &e3, 10);
        if (*e1 || *e2 || *e3 || step == 0 || first < 0 || last < 0 || first > 1000000000 ||
            last > 1000000000 || (last - first) / step < 0 ||
            (last - first) / step >= (long long)maxFiles)
            throw InputError(path + ": MetaImage data file pattern \"" + shown(dataFile) +
                             "\" is not a valid numbered range");
        // Only one %d (with an optional zero flag and width): the pattern never reaches printf.
        const std::string& pattern = words[0];
        const auto pct = pattern.find('%');
        std::size_t j = pct + 1;
        const bool zero = j < pattern.size() && pattern[j] == '0';
        int width = 0;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) &&
               width < 20)
            width = width * 10 + (pattern[j++] - '0');
        if (j >= pattern.size() || pattern[j] != 'd' || pattern.find('%', j) != std::string::npos)
            throw InputError(path + ": MetaImage data file pattern \"" + shown(pattern) +
                             "\" is not a name with one %d");
        for (long long i = first; step > 0 ? i <= last : i >= last; i += step) {
            std::string n = std::to_string(i);
            while (int(n.size()) < width)
                n.insert(n.begin(), zero ? '0' : ' ');
            h.data.parts.push_back(partFor(pattern.substr(0, pct) + n + pattern.substr(j + 1)));
        }
    } else {
        h.data.parts.push_back(partFor(dataFile));
    }
    if (h.data.parts.size() > 1 && headerSize == -1)
        throw InputError(
            path +
            ": MetaImage HeaderSize -1 with several data files, which this program does not read");
    return h;
}

// ---- VTK XML image ----

namespace {

struct Tag {
    std::string name;
    std::map<std::string, std::string> attributes;
    std::size_t begin = 0, end = 0;  // '<' and one past '>'
    bool closing = false, selfClosing = false;
};

// The next element tag at or after `pos` (comments, processing instructions skipped); false at
// the end of the text.
bool nextTag(const std::string& xml, std::size_t& pos, Tag& tag, const std::string& path) {
    while (true) {
        const std::size_t lt = xml.find('<', pos);
        if (lt == std::string::npos)
            return false;
        if (xml.compare(lt, 4, "<!--") == 0) {
            const std::size_t e = xml.find("-->", lt + 4);
            if (e == std::string::npos)
                return false;
            pos = e + 3;
            continue;
        }
        if (xml.compare(lt, 2, "<?") == 0 || xml.compare(lt, 2, "<!") == 0) {
            const std::size_t e = xml.find('>', lt);
            if (e == std::string::npos)
                return false;
            pos = e + 1;
            continue;
        }
        tag = Tag{};
        tag.begin = lt;
        std::size_t i = lt + 1;
        if (i < xml.size() && xml[i] == '/') {
            tag.closing = true;
            ++i;
        }
        while (i < xml.size() &&
               (std::isalnum(static_cast<unsigned char>(xml[i])) || xml[i] == '_' || xml[i] == ':'))
            tag.name += xml[i++];
        if (tag.name.empty())
            throw InputError(path + ": the VTK XML file is malformed near byte " +
                             std::to_string(lt));
        while (true) {
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (i >= xml.size())
                throw InputError(path + ": the VTK XML file ends inside a tag");
            if (xml[i] == '>') {
                ++i;
                break;
            }
            if (xml[i] == '/' && i + 1 < xml.size() && xml[i + 1] == '>') {
                tag.selfClosing = true;
                i += 2;
                break;
            }
            std::string key;
            while (i < xml.size() && !std::isspace(static_cast<unsigned char>(xml[i])) &&
                   xml[i] != '=' && xml[i] != '>' && xml[i] != '/')
                key += xml[i++];
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (key.empty() || i >= xml.size() || xml[i] != '=')
                throw InputError(path + ": the VTK XML file is malformed in the <" + tag.name +
                                 "> tag");
            ++i;
            while (i < xml.size() && std::isspace(static_cast<unsigned char>(xml[i])))
                ++i;
            if (i >= xml.size() || (xml[i] != '"' && xml[i] != '\''))
                throw InputError(path + ": the VTK XML file is malformed in the <" + tag.name +
                                 "> tag");
            const char quote = xml[i++];
            const std::size_t close = xml.find(quote, i);
            if (close == std::string::npos)
                throw InputError(path + ": the VTK XML file ends inside a tag");
            if (tag.attributes.size() < 100)
                tag.attributes[key] = xml.substr(i, std::min<std::size_t>(close - i, 4096));
            i = close + 1;
        }
        tag.end = i;
        pos = i;
        return true;
    }
}

std::string attribute(const Tag& t, const std::string& key, const std::string& fallback = "") {
    const auto it = t.attributes.find(key);
    return it == t.attributes.end() ? fallback : it->second;
}

}  // namespace

VtiHeader parseVtiHeader(const std::string& xml, const std::string& path) {
    VtiHeader h;
    std::size_t pos = 0;
    Tag tag;
    bool haveFile = false, haveImage = false, havePiece = false, inPointData = false;
    int pieces = 0;
    std::string scalarsName;
    std::vector<std::string> pointArrays;
    struct ArrayInfo {
        Tag tag;
        std::size_t textBegin, textEnd;
    };
    std::vector<ArrayInfo> arrays;
    while (nextTag(xml, pos, tag, path)) {
        if (tag.closing) {
            if (tag.name == "PointData")
                inPointData = false;
            if (tag.name == "ImageData")
                break;
            continue;
        }
        if (tag.name == "VTKFile") {
            haveFile = true;
            if (attribute(tag, "type") != "ImageData")
                throw InputError(path + ": a VTK XML \"" + shown(attribute(tag, "type")) +
                                 "\" file, not an image (ImageData)");
            const std::string order = attribute(tag, "byte_order", "LittleEndian");
            if (order != "LittleEndian" && order != "BigEndian")
                throw InputError(path + ": VTK byte_order \"" + shown(order) + "\" is not known");
            h.bigEndian = order == "BigEndian";
            const std::string header = attribute(tag, "header_type", "UInt32");
            if (header != "UInt32" && header != "UInt64")
                throw InputError(path + ": VTK header_type \"" + shown(header) + "\" is not known");
            h.header64 = header == "UInt64";
            const std::string compressor = attribute(tag, "compressor");
            if (!compressor.empty() && compressor != "vtkZLibDataCompressor")
                throw InputError(path + ": compressed with " + shown(compressor) +
                                 ", which this program does not read (zlib or none)");
            h.compressed = !compressor.empty();
        } else if (tag.name == "ImageData") {
            if (!haveFile)
                throw InputError(path + ": not a VTK XML file (no VTKFile element)");
            haveImage = true;
            const std::vector<double> e = numbersIn(attribute(tag, "WholeExtent"));
            if (e.size() != 6)
                throw InputError(path + ": the VTK image has no valid WholeExtent");
            for (int a = 0; a < 6; ++a) {
                if (!(std::abs(e[std::size_t(a)]) <= 1e12) ||
                    e[std::size_t(a)] != std::floor(e[std::size_t(a)]))
                    throw InputError(path + ": the VTK image's WholeExtent \"" +
                                     shown(attribute(tag, "WholeExtent")) + "\" is not valid");
                h.wholeExtent[std::size_t(a)] = (long long)e[std::size_t(a)];
            }
            for (int a = 0; a < 3; ++a)
                if (h.wholeExtent[std::size_t(2 * a + 1)] < h.wholeExtent[std::size_t(2 * a)])
                    throw InputError(path + ": the VTK image's WholeExtent \"" +
                                     shown(attribute(tag, "WholeExtent")) + "\" holds no voxels");
            const std::vector<double> o = numbersIn(attribute(tag, "Origin", "0 0 0"));
            const std::vector<double> s = numbersIn(attribute(tag, "Spacing", "1 1 1"));
            if (o.size() != 3 || s.size() != 3)
                throw InputError(path +
                                 ": the VTK image's Origin or Spacing does not hold 3 numbers");
            h.origin = {o[0], o[1], o[2]};
            h.spacing = {s[0], s[1], s[2]};
            h.directionGiven = tag.attributes.count("Direction") > 0;
            if (const std::string dir = attribute(tag, "Direction"); !dir.empty()) {
                const std::vector<double> m = numbersIn(dir);
                if (m.size() != 9)
                    throw InputError(path + ": the VTK image's Direction does not hold 9 numbers");
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c)
                        h.direction.m[std::size_t(r)][std::size_t(c)] = m[std::size_t(3 * r + c)];
            }
        } else if (tag.name == "Piece") {
            if (!haveImage)
                throw InputError(path + ": the VTK file has a Piece outside its ImageData");
            if (++pieces > 1)
                throw InputError(path +
                                 ": the VTK image is stored in several pieces, which this program "
                                 "does not read");
            havePiece = true;
            const std::vector<double> e = numbersIn(attribute(tag, "Extent"));
            for (int a = 0; a < 6 && e.size() == 6; ++a)
                if (e[std::size_t(a)] != double(h.wholeExtent[std::size_t(a)]))
                    throw InputError(path +
                                     ": the VTK image's piece covers only part of its WholeExtent, "
                                     "which this program does not read");
            if (e.size() != 6)
                throw InputError(path + ": the VTK image's Piece has no valid Extent");
        } else if (tag.name == "PointData") {
            inPointData = !tag.selfClosing;
            scalarsName = attribute(tag, "Scalars");
        } else if (tag.name == "DataArray" && inPointData && havePiece) {
            ArrayInfo a{tag, tag.end, tag.end};
            if (!tag.selfClosing) {
                const std::size_t close = xml.find("</DataArray>", tag.end);
                if (close == std::string::npos)
                    throw InputError(path + ": the VTK file ends inside a DataArray");
                a.textEnd = close;
                pos = close;
            }
            arrays.push_back(a);
        } else if (tag.name == "AppendedData") {
            break;
        }
    }
    if (!haveFile)
        throw InputError(path + ": not a VTK XML file (no VTKFile element)");
    if (!haveImage)
        throw InputError(path + ": the VTK file holds no ImageData element");
    const ArrayInfo* chosen = nullptr;
    for (const ArrayInfo& a : arrays)
        if (!scalarsName.empty() && attribute(a.tag, "Name") == scalarsName)
            chosen = &a;
    if (!chosen && scalarsName.empty() && arrays.size() == 1)
        chosen = &arrays.front();
    if (!chosen)
        throw InputError(
            path +
            ": the VTK image holds no scalar values (no point data array named as its scalars)");
    const Tag& t = chosen->tag;
    h.scalars = attribute(t, "Name");
    const std::string comps = attribute(t, "NumberOfComponents", "1");
    if (trim(comps) != "1")
        throw InputError(path + ": the VTK image holds " + shown(comps) +
                         " values per voxel (colour or vector data); "
                         "ClearView reads one scalar value per voxel");
    static const std::pair<const char*, VoxelType> kTypes[] = {
        {"Int8", VoxelType::Int8},       {"UInt8", VoxelType::UInt8},
        {"Int16", VoxelType::Int16},     {"UInt16", VoxelType::UInt16},
        {"Int32", VoxelType::Int32},     {"UInt32", VoxelType::UInt32},
        {"Int64", VoxelType::Int64},     {"UInt64", VoxelType::UInt64},
        {"Float32", VoxelType::Float32}, {"Float64", VoxelType::Float64},
        {"Char", VoxelType::Int8},       {"UChar", VoxelType::UInt8},
        {"Short", VoxelType::Int16},     {"UShort", VoxelType::UInt16},
        {"Int", VoxelType::Int32},       {"UInt", VoxelType::UInt32},
        {"Float", VoxelType::Float32},   {"Double", VoxelType::Float64}};
    const std::string type = attribute(t, "type");
    bool known = false;
    for (const auto& [name, vt] : kTypes)
        if (type == name) {
            h.type = vt;
            known = true;
        }
    if (!known)
        throw InputError(path + ": VTK array type \"" + shown(type) +
                         "\" is not a voxel type this program reads");
    h.format = attribute(t, "format", "ascii");
    if (h.format != "ascii" && h.format != "binary" && h.format != "appended")
        throw InputError(path + ": VTK array format \"" + shown(h.format) + "\" is not known");
    h.textBegin = chosen->textBegin;
    h.textEnd = chosen->textEnd;
    if (h.format == "appended") {
        const std::vector<double> off = numbersIn(attribute(t, "offset"));
        if (off.size() != 1 || !(off[0] >= 0 && off[0] <= 1e15) || off[0] != std::floor(off[0]))
            throw InputError(path + ": the VTK array's appended data offset is not valid");
        h.arrayOffset = std::uint64_t(off[0]);
        // <AppendedData encoding="raw|base64"> _DATA
        std::size_t p = pos;
        Tag app;
        bool haveAppended = tag.name == "AppendedData" && !tag.closing;
        if (haveAppended)
            app = tag;
        while (!haveAppended && nextTag(xml, p, app, path))
            if (app.name == "AppendedData" && !app.closing)
                haveAppended = true;
        if (!haveAppended)
            throw InputError(
                path + ": the VTK array's data are appended, but the file has no AppendedData");
        h.appendedEncoding = attribute(app, "encoding", "raw");
        if (h.appendedEncoding != "raw" && h.appendedEncoding != "base64")
            throw InputError(path + ": VTK appended data encoding \"" + shown(h.appendedEncoding) +
                             "\" is not known");
        const std::size_t underscore = xml.find('_', app.end);
        if (underscore == std::string::npos)
            throw InputError(path + ": the VTK appended data has no start mark ('_')");
        for (std::size_t k = app.end; k < underscore; ++k)
            if (!std::isspace(static_cast<unsigned char>(xml[k])))
                throw InputError(path + ": the VTK appended data has no start mark ('_')");
        h.appendedBegin = underscore + 1;
    }
    return h;
}

std::string decodeBase64(const char* text, std::size_t n, const std::string& path) {
    auto value = [](char c) -> int {
        if (c >= 'A' && c <= 'Z')
            return c - 'A';
        if (c >= 'a' && c <= 'z')
            return c - 'a' + 26;
        if (c >= '0' && c <= '9')
            return c - '0' + 52;
        if (c == '+')
            return 62;
        if (c == '/')
            return 63;
        return -1;
    };
    std::string out;
    out.reserve(n / 4 * 3);
    int group[4];
    int filled = 0, pads = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const char c = text[i];
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t')
            continue;
        if (c == '=') {
            if (filled < 2)
                throw InputError(path + ": the base64 data is damaged");
            group[filled++] = 0;
            ++pads;
        } else {
            const int v = value(c);
            if (v < 0 || pads > 0)
                throw InputError(path + ": the base64 data is damaged (character " +
                                 std::to_string(i) + ")");
            group[filled++] = v;
        }
        if (filled == 4) {
            const unsigned bits = unsigned(group[0]) << 18 | unsigned(group[1]) << 12 |
                                  unsigned(group[2]) << 6 | unsigned(group[3]);
            out += char((bits >> 16) & 0xff);
            if (pads < 2)
                out += char((bits >> 8) & 0xff);
            if (pads < 1)
                out += char(bits & 0xff);
            filled = 0;
            pads = 0;
        }
    }
    if (filled != 0)
        throw InputError(path + ": the base64 data is cut short");
    return out;
}

namespace {

// Reads `n` bytes at `offset` of the file (or of `bytes`); fewer at the end.
std::string bytesAt(const std::string& path, const std::shared_ptr<const std::string>& bytes,
                    std::uint64_t offset, std::size_t n) {
    if (bytes)
        return offset < bytes->size() ? bytes->substr(std::size_t(offset), n) : std::string();
    InputFile f(path, "a VTK image");
    if (offset >= f.size())
        return {};
    f.seek(offset);
    std::string out(std::size_t(std::min<std::uint64_t>(n, f.size() - offset)), '\0');
    out.resize(f.read(out.data(), out.size()));
    return out;
}

std::uint64_t headerWord(const std::string& b, std::size_t at, bool wide, bool bigEndian) {
    unsigned char raw[8] = {};
    const std::size_t n = wide ? 8 : 4;
    std::memcpy(raw, b.data() + at, n);
    if (bigEndian)
        std::reverse(raw, raw + n);
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < n; ++k)
        v |= std::uint64_t(raw[k]) << (8 * k);
    return v;
}

}  // namespace

VoxelData vtiVoxelData(const VtiHeader& h, const std::string& path, std::uint64_t fileSize,
                       const std::shared_ptr<const std::string>& fileBytes) {
    VoxelData d;
    d.dims = h.dims();
    d.type = h.type;
    d.bigEndian = h.bigEndian;
    const std::uint64_t need = d.bytes();
    const std::size_t word = h.header64 ? 8 : 4;

    if (h.format == "ascii") {
        if (!fileBytes)
            throw InputError(path + ": internal: the text of the VTK image is not at hand");
        VoxelPart p;
        p.bytes = fileBytes;
        p.offset = h.textBegin;
        p.length = h.textEnd - h.textBegin;
        p.encoding = VoxelPart::Encoding::Text;
        if (p.length == 0)
            throw InputError(path + ": the VTK image's array holds no values");
        d.parts.push_back(p);
        return d;
    }
    // The stored bytes of the array: `source` from `start` (base64 decoded into memory first).
    std::shared_ptr<const std::string> source = fileBytes;
    std::uint64_t start = 0, end = fileSize;
    if (h.format == "binary" || h.appendedEncoding == "base64") {
        if (!fileBytes)
            throw InputError(path + ": internal: the text of the VTK image is not at hand");
        std::size_t from = h.format == "binary" ? std::size_t(h.textBegin)
                                                : std::size_t(h.appendedBegin + h.arrayOffset);
        std::size_t to = h.format == "binary" ? std::size_t(h.textEnd) : fileBytes->size();
        if (from > fileBytes->size())
            throw InputError(path +
                             ": the VTK array's data offset lies beyond the end of the file");
        if (h.format != "binary") {  // appended base64: up to the closing tag
            const std::size_t close = fileBytes->find('<', from);
            if (close != std::string::npos)
                to = close;
            const std::size_t underscore = fileBytes->find('_', from);
            if (underscore != std::string::npos && underscore < to)
                to = underscore;
        }
        source = std::make_shared<const std::string>(
            decodeBase64(fileBytes->data() + from, to - from, path));
        start = 0;
        end = source->size();
    } else {
        start = h.appendedBegin + h.arrayOffset;
        if (start > fileSize)
            throw InputError(path +
                             ": the VTK array's data offset lies beyond the end of the file");
    }
    auto read = [&](std::uint64_t at, std::size_t n) {
        if (at > end || end - at < n)
            throw InputError(
                path +
                ": the VTK image's data are cut short (a block header lies beyond the file's end)");
        std::string b = bytesAt(path, source, at, n);
        if (b.size() < n)
            throw InputError(path + ": the VTK image's data are cut short");
        return b;
    };

    if (!h.compressed) {
        const std::uint64_t count = headerWord(read(start, word), 0, h.header64, h.bigEndian);
        if (count < need)
            throw InputError(path + ": the VTK image's data hold " + std::to_string(count) +
                             " bytes; its extent declares " + voxelSize(d.dims) + " of " +
                             nameOf(d.type) + " (" + std::to_string(need) + " bytes)");
        VoxelPart p;
        if (source)
            p.bytes = source;
        else
            p.file = path;
        p.offset = start + word;
        p.length = need;
        if (p.offset > end || end - p.offset < need)
            throw InputError(path + ": the VTK image's data end early: " +
                             std::to_string(end - std::min(end, p.offset)) + " of the " +
                             std::to_string(need) + " bytes its extent declares are in the file");
        d.parts.push_back(p);
        return d;
    }
    // Compressed: [blocks][block size][last block size][compressed size of each block], then the
    // blocks.
    const std::string head = read(start, 3 * word);
    const std::uint64_t blocks = headerWord(head, 0, h.header64, h.bigEndian);
    const std::uint64_t blockSize = headerWord(head, word, h.header64, h.bigEndian);
    const std::uint64_t lastSize = headerWord(head, 2 * word, h.header64, h.bigEndian);
    if (blocks == 0 || blockSize == 0 || blocks > (end - start) / word || lastSize > blockSize)
        throw InputError(path + ": the VTK image's compression header is damaged (" +
                         std::to_string(blocks) + " blocks of " + std::to_string(blockSize) +
                         " bytes)");
    const double total =
        double(blocks - 1) * double(blockSize) + double(lastSize ? lastSize : blockSize);
    if (total < double(need))
        throw InputError(path + ": the VTK image's compressed data inflate to " +
                         std::to_string(std::uint64_t(total)) + " bytes; its extent declares " +
                         voxelSize(d.dims) + " of " + nameOf(d.type) + " (" + std::to_string(need) +
                         " bytes)");
    if (total > double(need))
        throw InputError(path + ": the VTK image's compressed data claim " +
                         byteSize(std::uint64_t(std::min(total, 1e18))) +
                         ", far more than its extent declares (" + std::to_string(need) +
                         " bytes)");
    const std::string sizes = read(start + 3 * word, std::size_t(blocks) * word);
    std::uint64_t at = start + 3 * word + blocks * word;
    for (std::uint64_t b = 0; b < blocks; ++b) {
        const std::uint64_t c = headerWord(sizes, std::size_t(b) * word, h.header64, h.bigEndian);
        if (c == 0 || at > end || c > end - at)
            throw InputError(path + ": the VTK image's compressed block " + std::to_string(b + 1) +
                             " of " + std::to_string(blocks) + " lies beyond the end of the file");
        VoxelPart p;
        if (source)
            p.bytes = source;
        else
            p.file = path;
        p.offset = at;
        p.length = c;
        p.encoding = VoxelPart::Encoding::Compressed;
        p.inflatedLength = b + 1 < blocks || lastSize == 0 ? blockSize : lastSize;
        d.parts.push_back(p);
        at += c;
    }
    return d;
}

}  // namespace clearview::io
