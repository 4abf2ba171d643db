#include "io/MetaImageHeader.h"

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
#include "core/Text.h"
#include "io/ImageHeaders.h"

namespace clearview::io {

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
            throw InputError(path + ": malformed MetaImage header line \"" + shownValue(t) + "\"");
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
        throw InputError(path + ": a MetaImage \"" + shownValue(*o) + "\" object, not an image");
    const std::string* nd = field({"NDims"});
    if (!nd)
        throw InputError(path + ": the MetaImage header lacks NDims");
    const std::vector<double> ndv = numbersIn(*nd);
    if (ndv.size() != 1 || !(ndv[0] >= 1 && ndv[0] <= 10) || ndv[0] != std::floor(ndv[0]))
        throw InputError(path + ": MetaImage NDims \"" + shownValue(*nd) +
                         "\" is not a dimension count from 1 to 10");
    const int ndims = int(ndv[0]);
    const std::string* ds = field({"DimSize"});
    if (!ds)
        throw InputError(path + ": the MetaImage header lacks DimSize");
    const std::vector<double> size = numbersIn(*ds);
    if (int(size.size()) != ndims)
        throw InputError(path + ": MetaImage DimSize \"" + shownValue(*ds) + "\" does not give " +
                         std::to_string(ndims) + " sizes");
    for (double s : size)
        if (!(s >= 1 && s <= 1e9) || s != std::floor(s))
            throw InputError(path + ": MetaImage DimSize \"" + shownValue(*ds) +
                             "\" holds a size that is not a positive whole number");
    double volumes = 1;
    for (int a = 3; a < ndims; ++a)
        volumes *= size[std::size_t(a)];
    if (volumes > 1)
        throw InputError(
            path + ": a " + std::to_string(ndims) + "-D MetaImage holding " +
            formatNumber(volumes) +
            " volumes; ClearView shows one 3-D volume. Save the volume you want on its own");
    h.data.dims = {std::size_t(size[0]), ndims > 1 ? std::size_t(size[1]) : 1,
                   ndims > 2 ? std::size_t(size[2]) : 1};

    if (const auto* sp = field({"ElementSpacing", "ElementSize"})) {
        const std::vector<double> v = numbersIn(*sp);
        if (int(v.size()) < std::min(ndims, 3))
            throw InputError(path + ": MetaImage ElementSpacing \"" + shownValue(*sp) +
                             "\" does not give " + std::to_string(ndims) + " values");
        const char* axes[] = {"x", "y", "z"};
        for (int a = 0; a < std::min(ndims, 3); ++a) {
            if (!(v[std::size_t(a)] > 0) || !std::isfinite(v[std::size_t(a)]))
                throw InputError(path + ": the MetaImage voxel spacing along " + axes[a] + " is " +
                                 formatNumber(v[std::size_t(a)]) + " mm (ElementSpacing \"" +
                                 shownValue(*sp) + "\"); a spacing must be a positive number");
            h.spacing[std::size_t(a)] = v[std::size_t(a)];
        }
    }
    if (const auto* m = field({"TransformMatrix", "Rotation", "Orientation"}))
        h.oriented = !m->empty();
    if (const auto* ch = field({"ElementNumberOfChannels"}); ch && trim(*ch) != "1")
        throw InputError(path + ": the MetaImage holds " + shownValue(*ch) +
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
                             shownValue(*et) + "); ClearView reads one");
        throw InputError(path + ": MetaImage ElementType \"" + shownValue(*et) +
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
            throw InputError(path + ": MetaImage HeaderSize \"" + shownValue(*hs) +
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
            throw InputError(path + ": MetaImage data file pattern \"" + shownValue(dataFile) +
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
            throw InputError(path + ": MetaImage data file pattern \"" + shownValue(dataFile) +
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
            throw InputError(path + ": MetaImage data file pattern \"" + shownValue(pattern) +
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

}  // namespace clearview::io
